"""The three controllers wired together through their ports, closed around a scripted
stand-in for the plant and sensors: one whole grasp-lift-move-release handshake."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource

from tactile_drake.arm import geometry as geo
from tactile_drake.arm import frames
from tactile_drake.control.arm_trajectory import ArmPhase, ArmTrajectory, ArmTrajectoryConfig
from tactile_drake.control.finger_controller import FingerController, FingerMode
from tactile_drake.control.handshake import ArmCommand, FingerStatus
from tactile_drake.control.stiffness import STIFFNESS_CLASSES, StiffnessClassifier

N = 41
THETA = np.concatenate([[0.0], np.full(40, 0.6)])
PHI = np.concatenate([[0.0], np.linspace(0, 2 * np.pi, 40, endpoint=False)])
GRASP_Q = np.array([0.0, np.pi / 2, np.pi / 2] * 2)
R_AG_FG = frames.R_y(np.pi / 2)  # fingers point down: z_FG = +x_AG


class ScriptedWorld(LeafSystem):
    """Every 100 ms: each finger presses a 50 mm wide object (|x_FG| < 30 mm for the dome
    centre) with 1 N/mm; while the arm lifts (x_AG decreasing) the object slips +x_AG;
    until the grip reaches NO_SLIP_FORCE on both fingers; once the FG origin is below
    GROUND_X_AG at the release site it slips -x_AG. Force and slip sit on the
    pole element, whose displacement maps to AG exactly in the grasp posture."""
    GROUND_X_AG = 0.205
    SLIP = 0.01e-3
    NO_SLIP_FORCE = 1.3
    RELEASE_SITE_Z_AG = -0.15  # the ground at B-C (z_AG = -0.1), not the grasp table

    def __init__(self):
        super().__init__()
        self._targets = self.DeclareVectorInputPort(name="fingertip_targets", size=2)
        self._p_AG = self.DeclareVectorInputPort(name="p_AG_FG", size=3)
        self._forces = [self.DeclareDiscreteState(3 * N) for _ in (1, 2)]
        self._displacements = [self.DeclareDiscreteState(2 * N) for _ in (1, 2)]
        self._sample = self.DeclareDiscreteState([-1.0])
        self._last_x_AG = self.DeclareDiscreteState([0.0])
        for k in (0, 1):
            self.DeclareStateOutputPort(f"finger{k + 1}_element_forces", self._forces[k])
            self.DeclareStateOutputPort(f"finger{k + 1}_displacements",
                                        self._displacements[k])
        self.DeclareStateOutputPort("sensor_sample", self._sample)
        self.DeclarePeriodicDiscreteUpdateEvent(0.1, 0.0, self._update)
        R_AG_S = [R_AG_FG @ frames.R_FG_S(*geo.FINGER_MOUNT_ANGLES[f], *GRASP_Q[:3])
                  for f in geo.FINGER_NAMES]
        self._dxy_plus_x_AG = [(R.T @ [1.0, 0.0, 0.0])[:2] for R in R_AG_S]

    def _update(self, context, discrete_state):
        x_FG = self._targets.Eval(context)
        x_AG, _, z_AG = self._p_AG.Eval(context)
        last_x_AG = context.get_discrete_state(self._last_x_AG).value()[0]
        forces = 1000.0 * np.maximum(0.0, 0.030 - np.abs(x_FG))
        gripped = forces.min() > 0.3
        slip = 0.0
        if gripped and x_AG > self.GROUND_X_AG and z_AG > self.RELEASE_SITE_Z_AG:
            slip = -self.SLIP
        elif forces.min() < self.NO_SLIP_FORCE and x_AG < last_x_AG - 1e-9:
            slip = self.SLIP
        for k in (0, 1):
            element_forces = np.zeros((N, 3))
            element_forces[0, 2] = forces[k]
            displacements = np.zeros((N, 2))
            displacements[0] = slip * self._dxy_plus_x_AG[k]
            discrete_state.set_value(self._forces[k], element_forces.ravel())
            discrete_state.set_value(self._displacements[k], displacements.ravel())
        discrete_state.set_value(
            self._sample, [context.get_discrete_state(self._sample).value()[0] + 1])
        discrete_state.set_value(self._last_x_AG, [x_AG])


def test_grasp_lift_move_release_handshake():
    builder = DiagramBuilder()
    arm = builder.AddNamedSystem("arm", ArmTrajectory(ArmTrajectoryConfig(
        fast_speed=0.05, slow_speed=0.01)))
    fingers = builder.AddNamedSystem("fingers", FingerController(THETA, PHI))
    classifier = builder.AddNamedSystem("classifier", StiffnessClassifier())
    world = builder.AddNamedSystem("world", ScriptedWorld())
    R_source = builder.AddSystem(ConstantVectorSource(R_AG_FG.ravel()))
    q_source = builder.AddSystem(ConstantVectorSource(GRASP_Q))
    connect = builder.Connect
    for k in (1, 2):
        for name in (f"finger{k}_element_forces", f"finger{k}_displacements"):
            connect(world.GetOutputPort(name), fingers.GetInputPort(name))
        name = f"finger{k}_element_forces"
        connect(world.GetOutputPort(name), classifier.GetInputPort(name))
    connect(world.GetOutputPort("sensor_sample"), fingers.GetInputPort("sensor_sample"))
    connect(fingers.GetOutputPort("classify_request"), classifier.GetInputPort("grasping"))
    for name in ("stiffness_class", "velocity_ratio"):
        connect(classifier.GetOutputPort(name), fingers.GetInputPort(name))
    connect(arm.GetOutputPort("arm_command"), fingers.GetInputPort("arm_command"))
    connect(fingers.GetOutputPort("status"), arm.GetInputPort("finger_status"))
    connect(fingers.GetOutputPort("grasp_offset_AG"), arm.GetInputPort("grasp_offset_AG"))
    connect(R_source.get_output_port(), fingers.GetInputPort("R_AG_FG"))
    connect(q_source.get_output_port(), fingers.GetInputPort("finger_joint_angles"))
    connect(fingers.GetOutputPort("fingertip_targets"),
            world.GetInputPort("fingertip_targets"))
    connect(arm.GetOutputPort("p_AG_FG_desired"), world.GetInputPort("p_AG_FG"))
    connect(arm.GetOutputPort("p_AG_FG_desired"), fingers.GetInputPort("p_AG_FG"))
    diagram = builder.Build()

    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    seen = []
    max_force = 0.0
    t = 0.0
    while t < 60.0:
        t += 0.1
        simulator.AdvanceTo(t)
        mode = FingerMode(int(fingers.GetOutputPort("mode").Eval(
            fingers.GetMyContextFromRoot(context))[0]))
        if not seen or seen[-1] != mode:
            seen.append(mode)
        world_context = world.GetMyContextFromRoot(context)
        max_force = max(max_force,
                        world.GetOutputPort("finger1_element_forces").Eval(world_context)[2])
        phase = arm.GetOutputPort("phase").Eval(arm.GetMyContextFromRoot(context))[0]
        if phase == ArmPhase.DONE:
            break
    assert phase == ArmPhase.DONE, f"arm stuck in {ArmPhase(int(phase)).name}"
    # (Read every 100 ms: the adaptive grasp's 0.8 N is reached within the sample the
    # class is latched on, so REPUSH can pass between two readings.)
    assert [m for m in seen if m != FingerMode.REPUSH] == [
        FingerMode.STANDBY, FingerMode.GRASP, FingerMode.CLASSIFY, FingerMode.HOLD,
        FingerMode.RELEASE_WATCH, FingerMode.LOOSEN, FingerMode.RELEASE_ENDED,
        FingerMode.STANDBY]
    classifier_context = classifier.GetMyContextFromRoot(context)
    index = int(classifier.GetOutputPort("stiffness_class").Eval(classifier_context)[0])
    assert STIFFNESS_CLASSES[index] == "hard"  # 0.2 N per 100 ms sample > 0.08 N
    assert 1.2 <= max_force < 1.8
    p_AG = arm.GetOutputPort("p_AG_FG_desired").Eval(arm.GetMyContextFromRoot(context))
    arm_config = ArmTrajectoryConfig()  # back at B, carry_lift above Table 1's
    np.testing.assert_allclose(p_AG, np.subtract(arm_config.p_AG_B,
                                                 [arm_config.carry_lift, 0.0, 0.0]),
                               atol=1e-12)
    status = fingers.GetOutputPort("status").Eval(fingers.GetMyContextFromRoot(context))
    assert status[0] == FingerStatus.STANDBY


def test_port_values_read_back_as_their_members():
    for cls in (FingerStatus, ArmCommand):
        for member in cls:
            assert cls.from_port_value(np.float64(member)) is member
            assert cls.from_port_value(float(member) + 1e-7) is member  # rounded
    assert ArmCommand.from_port_value(-0.0) is ArmCommand.NONE
    for bad in (np.nan, 17.0):
        with pytest.raises(ValueError):
            ArmCommand.from_port_value(bad)
