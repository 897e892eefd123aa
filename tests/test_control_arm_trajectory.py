"""Arm trajectory planner (seed 000 Tables 1-2, §IV steps 1-6) and its LeafSystem."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from tactile_drake.control.arm_trajectory import (
    PAPER_CARRY, PHASE_COMMAND, ArmPhase, ArmTrajectory, ArmTrajectoryConfig,
    ArmTrajectoryState, arm_step, move_toward)
from tactile_drake.control.handshake import ArmCommand, FingerStatus

CONFIG = ArmTrajectoryConfig(**PAPER_CARRY)  # Table 1 as the papers carry
DT = CONFIG.period
MM = 1e-3
# The paper's sequence (seed 000 §IV): the phase that follows each move on arrival.
PHASE_AFTER = {ArmPhase.MOVE1: ArmPhase.MOVE2, ArmPhase.MOVE2: ArmPhase.WAIT_GRASP,
               ArmPhase.MOVE3: ArmPhase.MOVE4, ArmPhase.MOVE4: ArmPhase.MOVE5,
               ArmPhase.MOVE5: ArmPhase.WAIT_RELEASE, ArmPhase.MOVE6: ArmPhase.DONE}


def _distance(a, b):
    return np.linalg.norm(np.subtract(a, b))


def _run_until(phase, p, status, stop_phase, max_ticks=100000):
    """Ticks until the planner enters stop_phase: (ticks, phase, p)."""
    for tick in range(1, max_ticks + 1):
        phase, p, _ = arm_step(phase, p, status, CONFIG)
        if phase == stop_phase:
            return tick, phase, p
    raise AssertionError(f"{stop_phase.name} not reached")


def test_default_waypoints_are_table_1():
    np.testing.assert_allclose(CONFIG.p_AG_A, np.array([185, 250, -165]) * MM)
    np.testing.assert_allclose(CONFIG.p_AG_grasp, np.array([220, 250, -200]) * MM)
    np.testing.assert_allclose(CONFIG.p_AG_C, np.array([230, 250, -100]) * MM)


@pytest.mark.parametrize("kwargs", [
    dict(fast_speed=0.0), dict(slow_speed=-0.002), dict(period=0.0),
    dict(p_AG_A=(0.1, 0.2)), dict(p_AG_C=(0.1, np.nan, 0.0))])
def test_config_validation(kwargs):
    with pytest.raises(ValueError, match=r"'arm_trajectory\.\w+(\[\d\])?' must be"):
        ArmTrajectoryConfig(**kwargs)


def test_move_toward_snaps_on_arrival():
    p, arrived = move_toward(np.zeros(3), [3.0, 4.0, 0.0], 1.0)
    np.testing.assert_allclose(p, [0.6, 0.8, 0.0])
    assert not arrived
    p, arrived = move_toward(p, [3.0, 4.0, 0.0], 10.0)
    assert arrived and np.array_equal(p, [3.0, 4.0, 0.0])


@pytest.mark.parametrize("phase, start, end, speed, status", [
    (ArmPhase.MOVE1, "p_AG_initial", "p_AG_A", 0.0065, FingerStatus.STANDBY),
    (ArmPhase.MOVE2, "p_AG_A", "p_AG_grasp", 0.002, FingerStatus.STANDBY),
    (ArmPhase.MOVE3, "p_AG_grasp", "p_AG_A", 0.002, FingerStatus.GRASPING_ENDED),
    (ArmPhase.MOVE4, "p_AG_A", "p_AG_B", 0.0065, FingerStatus.GRASPING_ENDED),
    (ArmPhase.MOVE5, "p_AG_B", "p_AG_C", 0.002, FingerStatus.RELEASING),
    (ArmPhase.MOVE6, "p_AG_C", "p_AG_B", 0.002, FingerStatus.STANDBY)])
def test_arrival_time_is_distance_over_speed(phase, start, end, speed, status):
    p0, p1 = getattr(CONFIG, start), getattr(CONFIG, end)
    ticks, _, p = _run_until(phase, np.array(p0), status, PHASE_AFTER[phase])
    np.testing.assert_allclose(p, p1, atol=1e-15)
    assert abs(ticks * DT - _distance(p0, p1) / speed) <= DT


def test_waits_at_the_grasp_point_until_grasping_ended():
    p = np.array(CONFIG.p_AG_grasp)
    phase = ArmPhase.WAIT_GRASP
    for status in (FingerStatus.STANDBY, FingerStatus.GRASPING) * 200:
        phase, p, _ = arm_step(phase, p, status, CONFIG)
        assert phase == ArmPhase.WAIT_GRASP and PHASE_COMMAND[phase] == ArmCommand.START_GRASP
        np.testing.assert_array_equal(p, CONFIG.p_AG_grasp)
    phase, p, _ = arm_step(phase, p, FingerStatus.GRASPING_ENDED, CONFIG)
    assert phase == ArmPhase.MOVE3
    # Lifting: x_AG decreases (x_AG points down).
    assert p[0] < CONFIG.p_AG_grasp[0]


def test_stops_descending_on_stand_by_arm_and_returns_after_release_ended():
    phase, p = ArmPhase.MOVE5, np.array(CONFIG.p_AG_B)
    for _ in range(100):
        phase, p, _ = arm_step(phase, p, FingerStatus.RELEASING, CONFIG)
    assert phase == ArmPhase.MOVE5 and PHASE_COMMAND[phase] == ArmCommand.START_RELEASE
    stopped_at = p.copy()
    for _ in range(50):
        phase, p, _ = arm_step(phase, p, FingerStatus.LOOSENING, CONFIG)
        assert phase == ArmPhase.WAIT_RELEASE
        np.testing.assert_array_equal(p, stopped_at)
    phase, p, _ = arm_step(phase, p, FingerStatus.RELEASE_ENDED, CONFIG)
    assert phase == ArmPhase.MOVE6 and PHASE_COMMAND[phase] == ArmCommand.RETURN
    ticks, phase, p = _run_until(phase, p, FingerStatus.STANDBY, ArmPhase.DONE)
    np.testing.assert_allclose(p, CONFIG.p_AG_B, atol=1e-15)
    assert abs((ticks + 1) * DT - _distance(stopped_at, CONFIG.p_AG_B) / 0.002) <= DT


@pytest.mark.parametrize("phase", [ArmPhase.MOVE3, ArmPhase.MOVE4])
def test_carry_contact_stops_the_carry_for_good(phase):
    p = np.array(CONFIG.p_AG_A)
    phase, p1, _ = arm_step(phase, p, FingerStatus.CARRY_CONTACT, CONFIG)
    assert phase == ArmPhase.HALTED and np.array_equal(p1, p)
    assert arm_step(phase, p1, FingerStatus.RELEASE_ENDED, CONFIG)[:2] == (phase, p1)


def test_reaching_C_without_release_waits_there():
    _, phase, p = _run_until(ArmPhase.MOVE5, np.array(CONFIG.p_AG_B),
                             FingerStatus.RELEASING, ArmPhase.WAIT_RELEASE)
    phase, p, _ = arm_step(phase, p, FingerStatus.RELEASING, CONFIG)
    assert phase == ArmPhase.WAIT_RELEASE
    np.testing.assert_allclose(p, CONFIG.p_AG_C)


def test_emergency_stop_halts_the_arm():
    p = np.array(CONFIG.p_AG_A)
    phase, p1, _ = arm_step(ArmPhase.MOVE4, p, FingerStatus.EMERGENCY_STOP, CONFIG)
    assert phase == ArmPhase.HALTED and np.array_equal(p1, p)
    assert arm_step(phase, p1, FingerStatus.GRASPING_ENDED, CONFIG)[:2] == (phase, p1)


def test_system_contract():
    system = ArmTrajectory()
    assert system.num_input_ports() == 2
    assert system.GetInputPort("finger_status").size() == 1
    assert system.GetInputPort("grasp_offset_AG").size() == 3
    assert system.num_output_ports() == 3
    assert system.GetOutputPort("p_AG_FG_desired").size() == 3
    assert system.GetOutputPort("arm_command").size() == 1
    assert system.GetOutputPort("phase").size() == 1
    context = system.CreateDefaultContext()
    assert system.get_step_state(context).phase == ArmPhase.MOVE1
    np.testing.assert_allclose(system.GetOutputPort("p_AG_FG_desired").Eval(context),
                               CONFIG.p_AG_initial)


def test_system_one_update_from_a_set_state():
    system = ArmTrajectory()
    simulator = Simulator(system)
    context = simulator.get_mutable_context()
    system.set_step_state(context, ArmTrajectoryState(
        ArmPhase.WAIT_GRASP, np.asarray(CONFIG.p_AG_grasp, float)))
    assert system.GetOutputPort("arm_command").Eval(context)[0] == ArmCommand.START_GRASP
    system.GetInputPort("finger_status").FixValue(context, [FingerStatus.GRASPING_ENDED])
    system.GetInputPort("grasp_offset_AG").FixValue(context, np.zeros(3))
    simulator.AdvanceTo(DT / 2)  # the update at t = 0
    assert system.GetOutputPort("phase").Eval(context)[0] == ArmPhase.MOVE3
    assert system.GetOutputPort("arm_command").Eval(context)[0] == ArmCommand.NONE
    assert system.get_step_state(context).phase == ArmPhase.MOVE3
    np.testing.assert_allclose(system.GetOutputPort("p_AG_FG_desired").Eval(context),
                               system.get_step_state(context).p_AG_FG)


def test_system_runs_move1_and_move2_then_commands_start_grasp():
    system = ArmTrajectory()
    simulator = Simulator(system)
    context = simulator.get_mutable_context()
    system.GetInputPort("finger_status").FixValue(context, [FingerStatus.STANDBY])
    system.GetInputPort("grasp_offset_AG").FixValue(context, np.zeros(3))
    simulator.AdvanceTo(DT / 2)  # the update at t = 0
    step = 0.0065 * DT
    p = system.GetOutputPort("p_AG_FG_desired").Eval(context)
    assert _distance(p, CONFIG.p_AG_initial) == pytest.approx(step)
    t_grasp = (_distance(CONFIG.p_AG_initial, CONFIG.p_AG_A) / 0.0065
               + _distance(CONFIG.p_AG_A, CONFIG.p_AG_grasp) / 0.002)
    simulator.AdvanceTo(t_grasp + 2 * DT)
    np.testing.assert_allclose(system.GetOutputPort("p_AG_FG_desired").Eval(context),
                               CONFIG.p_AG_grasp, atol=1e-15)
    assert system.GetOutputPort("phase").Eval(context)[0] == ArmPhase.WAIT_GRASP
    assert system.GetOutputPort("arm_command").Eval(context)[0] == ArmCommand.START_GRASP


def test_without_release_the_arm_carries_the_object_at_B():
    config = ArmTrajectoryConfig(release=False, **PAPER_CARRY)
    phase, p = ArmPhase.MOVE4, np.asarray(config.p_AG_A, float)
    for _ in range(10000):
        phase, p, _ = arm_step(phase, p, FingerStatus.GRASPING_ENDED, config)
        if phase != ArmPhase.MOVE4:
            break
    assert phase == ArmPhase.CARRY
    np.testing.assert_allclose(p, config.p_AG_B)
    assert PHASE_COMMAND[phase] == ArmCommand.NONE
    assert arm_step(phase, p, FingerStatus.GRASPING_ENDED, config)[:2] == (ArmPhase.CARRY, p)


def test_a_regrasp_sets_down_waits_for_the_open_fingers_and_moves_the_grasp_point():
    lifted = np.asarray(CONFIG.p_AG_grasp) + [-0.005, 0.0, 0.0]
    phase, p, _ = arm_step(ArmPhase.MOVE3, lifted, FingerStatus.PIVOTING, CONFIG)
    assert phase == ArmPhase.SET_DOWN and PHASE_COMMAND[phase] == ArmCommand.NONE
    assert _distance(p, lifted) == pytest.approx(CONFIG.slow_speed * DT)
    ticks, phase, p = _run_until(phase, p, FingerStatus.PIVOTING, ArmPhase.REGRASP_OPEN)
    np.testing.assert_allclose(p, CONFIG.p_AG_grasp)
    assert PHASE_COMMAND[phase] == ArmCommand.REGRASP
    assert arm_step(phase, p, FingerStatus.PIVOTING, CONFIG)[:2] == (phase, p)  # opening
    offset = np.array([0.0, 0.0, 0.008])
    phase, p, _ = arm_step(phase, p, FingerStatus.REGRASP_OPENED, CONFIG, offset)
    assert phase == ArmPhase.SHIFT and PHASE_COMMAND[phase] == ArmCommand.NONE
    assert _distance(p, CONFIG.p_AG_grasp) == pytest.approx(CONFIG.fast_speed * DT)
    while phase == ArmPhase.SHIFT:
        phase, p, _ = arm_step(phase, p, FingerStatus.REGRASP_OPENED, CONFIG, offset)
    assert phase == ArmPhase.WAIT_GRASP
    np.testing.assert_allclose(p, np.asarray(CONFIG.p_AG_grasp) + offset)
    # Grasped again: the lift starts from the moved grasp point.
    phase, _, _ = arm_step(phase, p, FingerStatus.GRASPING_ENDED, CONFIG, offset)
    assert phase == ArmPhase.MOVE3
