import numpy as np

from tactile_drake.arm import geometry as geo
from tactile_drake.control import arm_interface
from tactile_drake.control.arm_interface import ArmInterface, R_AG_FG_from_arm_joints
from tactile_drake.arm.kinematics import R_AG_FG_GRASP, joint_targets
from tactile_drake.station.builder import MakeStation
from tactile_drake.station.config import StationConfig


def test_contract():
    system = ArmInterface([0.18, 0.25, -0.1], (0.035, 0.035))
    assert system.num_input_ports() == 3 and system.num_output_ports() == 3
    assert system.GetInputPort("arm_state").size() == 22
    assert system.GetOutputPort("desired_state").size() == 22
    context = system.CreateDefaultContext()
    assert context.num_discrete_state_groups() == 1


def test_one_update_turns_task_targets_into_joint_targets():
    system = ArmInterface([0.18, 0.25, -0.1], (0.035, 0.035))
    context = system.CreateDefaultContext()
    p = np.array([0.22, 0.25, -0.2])
    system.GetInputPort("p_AG_FG_desired").FixValue(context, p)
    system.GetInputPort("fingertip_targets").FixValue(context, [0.03, -0.028])
    system.GetInputPort("arm_state").FixValue(context, np.zeros(22))
    update = system.EvalUniquePeriodicDiscreteUpdate(context)
    desired = update.get_vector(0).CopyToVector()
    assert np.allclose(desired[:11], joint_targets(p, 0.03, 0.028))
    assert np.all(desired[11:] == 0)


def test_measured_R_AG_FG_matches_drake_kinematics():
    diagram, station = MakeStation(StationConfig())
    plant = station.plant
    context = plant.CreateDefaultContext()
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = rng.uniform(-0.6, 0.6, size=11)
        plant.SetPositions(context, station.arm, q)
        X = plant.CalcRelativeTransform(context, plant.GetFrameByName("AG"),
                                        plant.GetFrameByName("FG"))
        assert np.allclose(R_AG_FG_from_arm_joints(q[:5]), X.rotation().matrix(), atol=1e-12)
    # The plant's arm positions come in arm_geometry.ALL_JOINTS order.
    starts = [plant.GetJointByName(n).position_start() for n in geo.ALL_JOINTS]
    assert starts == sorted(starts)


def test_grasp_orientation_from_ik():
    q = joint_targets(np.array([0.2, 0.25, -0.1]), 0.035, 0.035)
    assert np.allclose(R_AG_FG_from_arm_joints(q[:5]), R_AG_FG_GRASP, atol=1e-12)


def test_each_part_of_the_ik_runs_only_when_its_target_changes(monkeypatch):
    system = ArmInterface([0.18, 0.25, -0.1], (0.035, 0.035))
    calls = []
    for name in ("arm_ik", "finger_ik"):
        monkeypatch.setattr(arm_interface, name, lambda *args, _f=getattr(
            arm_interface, name), _name=name: calls.append(_name) or _f(*args))
    context = system.CreateDefaultContext()
    system.GetInputPort("arm_state").FixValue(context, np.zeros(22))
    desired, counts = [], []
    for p, targets in (([0.22, 0.25, -0.2], [0.03, -0.028]),
                       ([0.22, 0.25, -0.2], [0.03, -0.028]),  # nothing moved
                       ([0.21, 0.25, -0.2], [0.03, -0.028]),  # the arm moved
                       ([0.21, 0.25, -0.2], [0.03, -0.027])):  # finger 2 moved
        system.GetInputPort("p_AG_FG_desired").FixValue(context, p)
        system.GetInputPort("fingertip_targets").FixValue(context, targets)
        desired.append(system.EvalUniquePeriodicDiscreteUpdate(context).get_vector(0)
                       .CopyToVector())
        counts.append(calls.copy())
        calls.clear()
    assert counts == [["arm_ik", "finger_ik", "finger_ik"], [], ["arm_ik"], ["finger_ik"]]
    np.testing.assert_array_equal(desired[0], desired[1])
    # Bit for bit what the whole IK gives.
    for d, (p, (x1, x2)) in zip(desired[2:], (([0.21, 0.25, -0.2], (0.03, -0.028)),
                                              ([0.21, 0.25, -0.2], (0.03, -0.027)))):
        np.testing.assert_array_equal(d, np.concatenate([joint_targets(
            np.array(p), x1, -x2, R_AG_FG_GRASP), np.zeros(11)]))
