"""Finger controller (seed 000 §IV, seed 001 §IV): every transition of the pure state
machine, then the LeafSystem's contract and one update with fixed inputs."""

import dataclasses as dc

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from tactile_drake.arm import geometry as geo
from tactile_drake.arm import frames
from tactile_drake.control.finger_controller import (
    FingerController, FingerControllerConfig, FingerControllerInputs,
    FingerControllerState, FingerMode, HANDLERS, MODE_STATUS, PAPER_RULES, select_slip_AG,
    step)
from tactile_drake.control.handshake import ArmCommand, FingerStatus
from tactile_drake.control.stiffness import STIFFNESS_CLASSES, UNCLASSIFIED

N = 41
# A 41-element layout: the pole, then rings of 8, 16, 16 elements.
THETA = np.concatenate([[0.0], np.full(8, 0.35), np.full(16, 0.7), np.full(16, 1.05)])
PHI = np.concatenate([[0.0], np.linspace(0, 2 * np.pi, 8, endpoint=False),
                      np.linspace(0, 2 * np.pi, 16, endpoint=False),
                      np.linspace(0, 2 * np.pi, 16, endpoint=False)])
GRASP_Q = np.array([[0.0, np.pi / 2, np.pi / 2]] * 2)  # poles face each other
R_AG_FG = frames.R_y(np.pi / 2)  # fingers point down: z_FG = +x_AG
# The papers' rules but the pivot's (the `paper` preset is PAPER_RULES); the robust ones
# are tested at the end, the rules for unknown objects after them. A predicted limit is
# tested at F2 itself (force_limit_margin 0) unless a test says otherwise.
CONFIG = FingerControllerConfig(force_limit="measured", carry_contact="ignore",
                                hold_repush="classified", release_settle_samples=0,
                                grip="classified", too_heavy="ignore", grip_lost="ignore",
                                turning="ignore", release_fingers="either",
                                force_guard="ignore", force_limit_margin=0.0,
                                out_of_regrasps="carry_on")
DT = CONFIG.period
SOFT, HARD = STIFFNESS_CLASSES.index("soft"), STIFFNESS_CLASSES.index("hard")
SLIP = 0.01e-3  # m, a per-sample displacement well above dr_G = dr_L = 0.004 mm


def _forces(F1=0.0, F2=0.0):
    """Element forces (2, N, 3): each finger's total normal force on its pole element."""
    forces = np.zeros((2, N, 3))
    forces[:, 0, 2] = F1, F2
    return forces


def _inputs(**kwargs):
    values = dict(element_forces=_forces(), displacements=np.zeros((2, N, 2)), sample=0.0,
                  stiffness_class=UNCLASSIFIED, velocity_ratio=0.0,
                  arm_command=ArmCommand.NONE, R_AG_FG=R_AG_FG,
                  finger_joint_angles=GRASP_Q, p_AG_FG=np.array([0.22, 0.25, -0.2]))
    values.update(kwargs)
    return FingerControllerInputs(**values)


def _state(mode, x=(0.02, -0.02), **kwargs):
    return FingerControllerState(mode, np.array(x, float), **kwargs)


def _step(state, **kwargs):
    return step(state, _inputs(**kwargs), CONFIG, THETA, PHI)


def _pole_displacement_for(d_AG, finger):
    """The pole element's (dx, dy) whose image in AG is d_AG (tangent to the pole)."""
    R_AG_S = R_AG_FG @ frames.R_FG_S(*geo.FINGER_MOUNT_ANGLES[finger], *GRASP_Q[finger - 1])
    d_S = R_AG_S.T @ np.asarray(d_AG, float)
    assert abs(d_S[2]) < 1e-15
    return d_S[:2]


def _slip(x_AG, finger=1):
    displacements = np.zeros((2, N, 2))
    displacements[finger - 1, 0] = _pole_displacement_for([x_AG, 0.0, 0.0], finger)
    return displacements


@pytest.mark.parametrize("kwargs", [
    dict(grasp_speed=0.0), dict(max_force=-1.0), dict(slip_threshold_release=0.0),
    dict(firm_target_force=2.0), dict(soft_target_force=1.9),
    dict(contact_force=0.6), dict(initial_fingertip_x_FG=(0.005, -0.035)),
    dict(release="force"), dict(grip="none"), dict(force_drop_fraction=1.0),
    dict(believed_place_surface_height_mm=float("nan")), dict(fixed_grip_force=1.9),
    dict(fixed_grip_force=0.01)])
def test_config_validation(kwargs):
    with pytest.raises(ValueError, match="finger controller|'finger_controller[.]"):
        FingerControllerConfig(**kwargs)


def test_standby_waits_for_start_grasp():
    state = _step(FingerControllerState.initial(CONFIG))
    assert state.mode == FingerMode.STANDBY and state.status == FingerStatus.STANDBY
    np.testing.assert_array_equal(state.fingertip_x_FG, CONFIG.initial_fingertip_x_FG)


def test_start_grasp_closes_both_fingers_at_v0():
    state = _step(FingerControllerState.initial(CONFIG),
                  arm_command=ArmCommand.START_GRASP)
    assert state.mode == FingerMode.GRASP and state.status == FingerStatus.GRASPING
    np.testing.assert_allclose(state.fingertip_x_FG - CONFIG.initial_fingertip_x_FG,
                               [-0.002 * DT, 0.002 * DT], atol=1e-15)


def test_contact_by_force_on_a_new_sample():
    state = _state(FingerMode.GRASP, last_sample=3.0)
    out = _step(state, element_forces=_forces(0.06, 0.0), sample=3.0)
    assert out.mode == FingerMode.GRASP  # same sample: already judged
    out = _step(state, element_forces=_forces(0.04, 0.04), sample=4.0)
    assert out.mode == FingerMode.GRASP  # below contact_force on each finger
    out = _step(state, element_forces=_forces(0.06, 0.0), sample=4.0)
    assert out.mode == FingerMode.CLASSIFY and out.classify_request
    assert out.status == FingerStatus.GRASPING


def test_contact_by_displacement():
    displacements = np.zeros((2, N, 2))
    displacements[1, 7] = (0.003e-3, 0.003e-3)  # |d| = 0.0042 mm > dr
    out = _step(_state(FingerMode.GRASP), displacements=displacements, sample=1.0)
    assert out.mode == FingerMode.CLASSIFY


def test_classify_keeps_pushing_at_v0_until_the_class_latches():
    state = _state(FingerMode.CLASSIFY)
    out = _step(state, element_forces=_forces(0.1, 0.1))
    assert out.mode == FingerMode.CLASSIFY
    np.testing.assert_allclose(out.fingertip_x_FG - state.fingertip_x_FG,
                               [-0.002 * DT, 0.002 * DT], atol=1e-15)
    out = _step(state, stiffness_class=HARD, velocity_ratio=1.25)
    assert out.mode == FingerMode.REPUSH and not out.classify_request


@pytest.mark.parametrize("ratio", [0.25, 1.0, 1.25])
def test_repush_speed_is_vp_times_ratio(ratio):
    state = _state(FingerMode.REPUSH)
    out = _step(state, element_forces=_forces(0.2, 0.2), stiffness_class=HARD,
                velocity_ratio=ratio)
    np.testing.assert_allclose(out.fingertip_x_FG - state.fingertip_x_FG,
                               [-0.002 * ratio * DT, 0.002 * ratio * DT], atol=1e-15)


def _steady(mode, forces):
    """A state whose last sample read `forces` (2,) N, so a sample reading them again
    shows no rise."""
    return _state(mode, sample_forces=np.array(forces, float))


def test_soft_repush_stops_at_F1():
    soft = dict(stiffness_class=SOFT, velocity_ratio=0.25)
    state = _steady(FingerMode.REPUSH, (0.49, 0.6))
    out = _step(state, element_forces=_forces(0.49, 0.6), **soft)
    assert out.mode == FingerMode.REPUSH
    # finger 2 reached F1 and waits; finger 1 keeps closing
    np.testing.assert_allclose(out.fingertip_x_FG - state.fingertip_x_FG,
                               [-0.002 * 0.25 * DT, 0.0], atol=1e-15)
    state = _steady(FingerMode.REPUSH, (0.5, 0.6))
    out = _step(state, element_forces=_forces(0.5, 0.6), **soft)
    assert out.mode == FingerMode.HOLD and out.status == FingerStatus.GRASPING_ENDED
    np.testing.assert_array_equal(out.fingertip_x_FG, state.fingertip_x_FG)


def test_hard_repush_goes_past_F1_to_the_firm_target():
    hard = dict(stiffness_class=HARD, velocity_ratio=1.25)
    out = _step(_steady(FingerMode.REPUSH, (0.9, 0.9)), element_forces=_forces(0.9, 0.9),
                **hard)
    assert out.mode == FingerMode.REPUSH
    out = _step(_steady(FingerMode.REPUSH, (1.2, 1.3)), element_forces=_forces(1.2, 1.3),
                **hard)
    assert out.mode == FingerMode.HOLD


def test_repush_stops_a_sample_early_when_the_force_is_climbing():
    """0.6 -> 1.0 N in one sample: the next reads ~1.4 N, past the 1.2 N target, so the
    finger stops now, while a finger whose force is steady at 1.0 N keeps closing."""
    hard = dict(stiffness_class=HARD, velocity_ratio=1.25)
    state = _state(FingerMode.REPUSH, sample_forces=np.array([0.6, 1.0]))
    next_state = _step(state, element_forces=_forces(1.0, 1.0), **hard)
    assert next_state.mode == FingerMode.REPUSH
    np.testing.assert_allclose(next_state.fingertip_x_FG - state.fingertip_x_FG,
                               [0.0, 0.002 * 1.25 * DT], atol=1e-15)
    # Between samples the extrapolation holds: no new sample, same decision.
    out = _step(next_state, element_forces=_forces(1.0, 1.0), **hard)
    np.testing.assert_allclose(out.fingertip_x_FG - next_state.fingertip_x_FG,
                               [0.0, 0.002 * 1.25 * DT], atol=1e-15)


def test_a_hold_that_settled_below_the_grasp_force_is_topped_up():
    """HOLD began on the extrapolated force; the grip then read 0.45 N < F1 = 0.5 N."""
    soft = dict(stiffness_class=SOFT, velocity_ratio=0.25)
    state = _state(FingerMode.HOLD, last_sample=0.0, sample_forces=np.array([0.45, 0.6]))
    state = _step(state, element_forces=_forces(0.45, 0.6), sample=1.0, **soft)
    assert state.mode == FingerMode.HOLD
    assert state.repush_remaining > 0.0  # one hold re-push step has begun
    state = _state(FingerMode.HOLD, last_sample=0.0, sample_forces=np.array([0.5, 0.6]))
    state = _step(state, element_forces=_forces(0.5, 0.6), sample=1.0, **soft)
    assert state.repush_remaining == 0.0


@pytest.mark.parametrize("mode", [FingerMode.GRASP, FingerMode.CLASSIFY, FingerMode.REPUSH])
def test_F2_is_an_emergency_stop_while_closing(mode):
    state = _state(mode)
    out = _step(state, element_forces=_forces(0.3, 1.8), stiffness_class=HARD,
                velocity_ratio=1.25)
    assert out.mode == FingerMode.EMERGENCY_STOP
    assert out.status == FingerStatus.EMERGENCY_STOP
    np.testing.assert_array_equal(out.fingertip_x_FG, state.fingertip_x_FG)
    # final: nothing moves afterwards
    state = _step(state=dc.replace(state, mode=out.mode),
                  arm_command=ArmCommand.START_GRASP)
    assert state.mode == FingerMode.EMERGENCY_STOP


@pytest.mark.parametrize("mode", [FingerMode.HOLD, FingerMode.RELEASE_WATCH])
def test_F2_caps_a_hold_repush(mode):
    state = _state(mode, repush_remaining=1e-4)
    new = _step(state, element_forces=_forces(1.85, 1.0), velocity_ratio=1.0)
    assert new.mode == mode and new.repush_remaining == 0.0
    np.testing.assert_array_equal(new.fingertip_x_FG, state.fingertip_x_FG)
    # A (+x_AG) slip seen at F2 does not tighten the grip either.
    out = _step(state, element_forces=_forces(1.0, 1.8), displacements=_slip(+SLIP),
                sample=1.0, velocity_ratio=1.0)
    np.testing.assert_array_equal(out.fingertip_x_FG, state.fingertip_x_FG)


def test_slip_during_hold_repushes_one_step_once_per_sample():
    state = _state(FingerMode.HOLD, last_sample=0.0)
    displacements = np.zeros((2, N, 2))
    displacements[0, 12] = (0.0, 0.005e-3)  # one element above dr_G
    x0 = state.fingertip_x_FG.copy()
    for _ in range(6):  # the same sample, seen every tick
        state = _step(state, displacements=displacements, sample=1.0,
                      velocity_ratio=1.0)
        assert state.mode == FingerMode.HOLD
    closed = (x0 - state.fingertip_x_FG) * [1, -1]
    np.testing.assert_allclose(closed, CONFIG.hold_repush_distance, rtol=1e-12)
    assert state.repush_remaining == 0.0
    # Below dr_G: no re-push.
    displacements[0, 12] = (0.0, 0.003e-3)
    out = _step(state, displacements=displacements, sample=2.0, velocity_ratio=1.0)
    np.testing.assert_array_equal(out.fingertip_x_FG, state.fingertip_x_FG)


@pytest.mark.parametrize("rule, ratio, speed", [
    ("classified", 0.25, 0.002 * 0.25), ("fast", 0.25, 0.002),  # soft: caught at v_p
    ("classified", 1.25, 0.002 * 1.25), ("fast", 1.25, 0.002 * 1.25)])
def test_a_hold_repush_step_closes_at_the_rules_speed(rule, ratio, speed):
    config = dc.replace(CONFIG, hold_repush=rule)
    state = _state(FingerMode.HOLD, last_sample=0.0)
    out = step(state, _inputs(displacements=_slip(0.01e-3), sample=1.0,
                              velocity_ratio=ratio), config, THETA, PHI)
    np.testing.assert_allclose(state.fingertip_x_FG - out.fingertip_x_FG,
                               [speed * DT, -speed * DT], atol=1e-15)


def test_no_hold_repush_starts_above_the_hold_force_limit():
    """F is read every 100 ms, so a step that starts just under F2 would end above it."""
    displacements = np.zeros((2, N, 2))
    displacements[0, 12] = (0.0, SLIP)
    for F, moves in ((CONFIG.hold_max_force - 0.01, True), (CONFIG.hold_max_force, False)):
        state = _state(FingerMode.HOLD, last_sample=0.0)
        out = _step(state, displacements=displacements, sample=1.0, velocity_ratio=1.0,
                    element_forces=_forces(F, F))
        assert np.any(out.fingertip_x_FG != state.fingertip_x_FG) == moves


def test_a_grip_short_of_its_friction_margin_re_pushes_without_slip():
    """A load that outgrows the grip slides steadily and moves no centroid; the measured
    shear it puts on the elements still shows it."""
    forces = _forces(0.5, 0.5)
    state = _state(FingerMode.HOLD, last_sample=0.0)
    forces[0, 0, :2] = (0.2, 0.0)  # T_1 = 0.2 N: 0.5 N >= 2 x 0.2 N, enough
    out = _step(state, element_forces=forces, sample=1.0, velocity_ratio=1.0)
    np.testing.assert_array_equal(out.fingertip_x_FG, state.fingertip_x_FG)
    forces[0, 0, :2] = (0.3, 0.0)  # 0.5 N < 2 x 0.3 N: tighten
    out = _step(state, element_forces=forces, sample=1.0, velocity_ratio=1.0)
    assert np.all(out.fingertip_x_FG * [1, -1] < state.fingertip_x_FG * [1, -1])
    off = dc.replace(CONFIG, grip_margin=0.0)
    out = step(state, _inputs(element_forces=forces, sample=1.0, velocity_ratio=1.0),
               off, THETA, PHI)
    np.testing.assert_array_equal(out.fingertip_x_FG, state.fingertip_x_FG)


def test_a_sample_taken_while_the_fingers_moved_is_not_slip():
    """The fingers' own re-push spreads the contact patch and moves centroids; only a
    sample over which the fingers stood still may count as slip."""
    state = _state(FingerMode.HOLD, last_sample=0.0, moved=True)
    displacements = np.zeros((2, N, 2))
    displacements[0, 12] = (0.0, 0.005e-3)
    x0 = state.fingertip_x_FG.copy()
    state = _step(state, displacements=displacements, sample=1.0, velocity_ratio=1.0)
    np.testing.assert_array_equal(state.fingertip_x_FG, x0)  # ignored, and now settled
    assert not state.moved
    state = _step(state, displacements=displacements, sample=2.0, velocity_ratio=1.0)
    assert np.all(state.fingertip_x_FG * [1, -1] < x0 * [1, -1])  # this one re-pushes
    assert state.moved
    # A -x_AG slip seen on a sample after motion does not release either.
    state = _state(FingerMode.RELEASE_WATCH, last_sample=0.0, moved=True)
    state = _step(state, displacements=_slip(-SLIP), sample=1.0)
    assert state.mode == FingerMode.RELEASE_WATCH


def test_start_release_starts_watching():
    out = _step(_state(FingerMode.HOLD), arm_command=ArmCommand.START_RELEASE)
    assert out.mode == FingerMode.RELEASE_WATCH and out.status == FingerStatus.RELEASING


@pytest.mark.parametrize("finger", geo.FINGER_NAMES)
def test_minus_x_AG_slip_during_release_loosens(finger):
    state = _state(FingerMode.RELEASE_WATCH)
    state = _step(state, displacements=_slip(-SLIP, finger), sample=1.0,
                  arm_command=ArmCommand.START_RELEASE)
    assert state.mode == FingerMode.LOOSEN and state.status == FingerStatus.LOOSENING
    np.testing.assert_allclose(state.slip_AG[finger - 1], [-SLIP, 0, 0], atol=1e-15)
    np.testing.assert_allclose(state.fingertip_x_FG, [0.02 + 0.002 * DT, -0.02 - 0.002 * DT],
                               atol=1e-15)
    ticks = 1
    while state.mode == FingerMode.LOOSEN:
        state = _step(state, sample=1.0)
        ticks += 1
    assert state.mode == FingerMode.RELEASE_ENDED
    assert state.status == FingerStatus.RELEASE_ENDED
    assert ticks == round(CONFIG.loosen_distance / (CONFIG.loosen_speed * DT))
    np.testing.assert_allclose(state.fingertip_x_FG, [0.03, -0.03], atol=1e-12)
    out = _step(state, arm_command=ArmCommand.RETURN)
    assert out.mode == FingerMode.STANDBY


def test_plus_x_AG_slip_during_release_does_not_release():
    state = _state(FingerMode.RELEASE_WATCH)
    out = _step(state, displacements=_slip(+SLIP, 1), sample=1.0, velocity_ratio=1.0)
    assert out.mode == FingerMode.RELEASE_WATCH
    np.testing.assert_allclose(out.slip_AG[0], [SLIP, 0, 0], atol=1e-15)
    # It tightens the grip instead, as in HOLD.
    assert out.fingertip_x_FG[0] < state.fingertip_x_FG[0]


def test_sideways_slip_while_watching_for_the_ground_does_not_move_the_fingers():
    displacements = np.zeros((2, N, 2))
    displacements[0, 0] = _pole_displacement_for([0.0, SLIP, 0.0], 1)  # sideways: y_AG
    state = _state(FingerMode.RELEASE_WATCH)
    new = _step(state, displacements=displacements, sample=1.0, velocity_ratio=1.0)
    assert new.mode == FingerMode.RELEASE_WATCH
    np.testing.assert_array_equal(new.fingertip_x_FG, state.fingertip_x_FG)
    assert not new.moved  # the next sample still counts


def test_small_minus_x_AG_slip_does_not_release():
    out = _step(_state(FingerMode.RELEASE_WATCH), displacements=_slip(-0.003e-3),
                sample=1.0)
    assert out.mode == FingerMode.RELEASE_WATCH


def test_release_slip_is_read_from_the_max_force_slipping_element():
    displacements = _slip(+SLIP, 1)            # pole: slipping, +x_AG
    displacements[0, 5] = (0.001e-3, 0.0)      # element 5: not slipping
    forces = np.zeros((N, 3))
    forces[0, 2], forces[5, 2], forces[9, 2] = 0.2, 0.9, 0.1
    d_AG = select_slip_AG(displacements[0], forces, THETA, PHI, GRASP_Q[0],
                          geo.FINGER_MOUNT_ANGLES[1], R_AG_FG,
                          CONFIG.slip_threshold_release)
    np.testing.assert_allclose(d_AG, [SLIP, 0, 0], atol=1e-15)
    assert not select_slip_AG(np.zeros((N, 2)), forces, THETA, PHI, GRASP_Q[0],
                              geo.FINGER_MOUNT_ANGLES[1], R_AG_FG, 1e-6).any()


def test_fingers_never_cross_the_minimum_separation():
    half = CONFIG.min_fingertip_separation / 2
    out = _step(_state(FingerMode.GRASP, x=(half + 1e-5, -half - 1e-5)))
    np.testing.assert_allclose(out.fingertip_x_FG, [half, -half])


INPUTS = {"finger1_element_forces": 3 * N, "finger2_element_forces": 3 * N,
          "finger1_displacements": 2 * N, "finger2_displacements": 2 * N,
          "sensor_sample": 1, "stiffness_class": 1, "velocity_ratio": 1,
          "arm_command": 1, "R_AG_FG": 9, "finger_joint_angles": 6, "p_AG_FG": 3}
OUTPUTS = {"fingertip_targets": 2, "status": 1, "classify_request": 1, "mode": 1,
           "slip_AG": 6, "grasp_offset_AG": 3, "regrasps": 1}


def test_system_contract():
    system = FingerController(THETA, PHI)
    assert system.num_input_ports() == len(INPUTS)
    for name, size in INPUTS.items():
        assert system.GetInputPort(name).size() == size
    assert system.num_output_ports() == len(OUTPUTS)
    for name, size in OUTPUTS.items():
        assert system.GetOutputPort(name).size() == size
    context = system.CreateDefaultContext()
    assert system.get_step_state(context).mode == FingerMode.STANDBY
    np.testing.assert_array_equal(system.GetOutputPort("fingertip_targets").Eval(context),
                                  CONFIG.initial_fingertip_x_FG)
    with pytest.raises(ValueError, match="finger controller"):
        FingerController(THETA, PHI[:-1])


def test_system_one_update_releases_on_minus_x_AG_slip():
    """HOLD -> RELEASE_WATCH -> LOOSEN through the ports, one 25 ms update each."""
    system = FingerController(THETA, PHI, CONFIG)
    simulator = Simulator(system)
    context = simulator.get_mutable_context()
    values = dict(finger1_element_forces=_forces(0.6, 0.6)[0].ravel(),
                  finger2_element_forces=_forces(0.6, 0.6)[1].ravel(),
                  finger1_displacements=np.zeros(2 * N),
                  finger2_displacements=np.zeros(2 * N),
                  sensor_sample=[0.0], stiffness_class=[SOFT], velocity_ratio=[0.25],
                  arm_command=[ArmCommand.START_RELEASE], R_AG_FG=R_AG_FG.ravel(),
                  finger_joint_angles=GRASP_Q.ravel(), p_AG_FG=[0.2, 0.25, -0.1])
    for name, value in values.items():
        system.GetInputPort(name).FixValue(context, value)
    mode_port = system.GetOutputPort("mode")
    system.set_step_state(context, dc.replace(system.get_step_state(context),
                                              mode=FingerMode.HOLD))
    assert mode_port.Eval(context)[0] == FingerMode.HOLD
    simulator.AdvanceTo(0.0)  # applies the update at t = 0
    assert mode_port.Eval(context)[0] == FingerMode.RELEASE_WATCH
    assert system.GetOutputPort("status").Eval(context)[0] == FingerStatus.RELEASING
    system.GetInputPort("finger2_displacements").FixValue(context, _slip(-SLIP, 2)[1].ravel())
    system.GetInputPort("sensor_sample").FixValue(context, [1.0])
    simulator.AdvanceTo(1.5 * DT)  # applies the update at t = DT
    assert mode_port.Eval(context)[0] == FingerMode.LOOSEN
    assert system.GetOutputPort("status").Eval(context)[0] == FingerStatus.LOOSENING
    np.testing.assert_allclose(system.GetOutputPort("slip_AG").Eval(context)[3:],
                               [-SLIP, 0, 0], atol=1e-15)
    np.testing.assert_allclose(system.GetOutputPort("fingertip_targets").Eval(context),
                               np.array(CONFIG.initial_fingertip_x_FG) + [0.002 * DT, -0.002 * DT],
                               atol=1e-15)


# ---------------------------------------------------------------------------------------
# The baselines (finger_rules.py) wired into the state machine.

def _config(**kwargs):
    return dc.replace(CONFIG, **kwargs)


def test_the_rule_settings_are_validated_by_name():
    with pytest.raises(ValueError, match="'finger_controller.release' must be one of "
                                         "'slip_direction', 'force_drop', 'known_height', "
                                         "got 'height'"):
        FingerControllerConfig(release="height")
    with pytest.raises(ValueError, match="grip' must be one of 'classified', 'fixed'"):
        FingerControllerConfig(grip="firm")


def test_start_grasp_remembers_the_hand_height():
    out = _step(FingerControllerState.initial(CONFIG), arm_command=ArmCommand.START_GRASP,
                p_AG_FG=np.array([0.221, 0.25, -0.2]))
    assert out.x_AG_at_grasp == 0.221


def test_known_height_releases_at_the_believed_table_without_slip():
    config = _config(release="known_height", believed_place_surface_height_mm=20.0)
    state = _state(FingerMode.RELEASE_WATCH, x_AG_at_grasp=0.220)
    for x_AG, mode in ((0.1995, FingerMode.RELEASE_WATCH), (0.2, FingerMode.LOOSEN)):
        out = step(state, _inputs(p_AG_FG=np.array([x_AG, 0.25, -0.1])), config, THETA, PHI)
        assert out.mode == mode
    # ... and a -x_AG slip above it does not release
    out = step(state, _inputs(p_AG_FG=np.array([0.19, 0.25, -0.1]),
                              displacements=_slip(-SLIP), sample=1.0), config, THETA, PHI)
    assert out.mode == FingerMode.RELEASE_WATCH


def test_force_drop_remembers_the_load_and_releases_when_the_ground_takes_it():
    config = _config(release="force_drop", force_drop_fraction=0.5)
    forces = _forces(0.5, 0.5)
    forces[:, 0, 0] = 0.05  # each finger carries 0.05 N of shear
    watching = step(_state(FingerMode.HOLD), _inputs(element_forces=forces,
                                                     arm_command=ArmCommand.START_RELEASE),
                    config, THETA, PHI)
    assert watching.mode == FingerMode.RELEASE_WATCH
    np.testing.assert_allclose(watching.release_reference, [1.0, 0.1], atol=1e-12)
    # A -x_AG slip with the load still carried does not release.
    out = step(watching, _inputs(element_forces=forces, displacements=_slip(-SLIP),
                                 sample=1.0, arm_command=ArmCommand.START_RELEASE),
               config, THETA, PHI)
    assert out.mode == FingerMode.RELEASE_WATCH
    forces[:, 0, 0] = 0.02  # the ground carries most of the weight
    out = step(watching, _inputs(element_forces=forces, sample=1.0,
                                 arm_command=ArmCommand.START_RELEASE), config, THETA, PHI)
    assert out.mode == FingerMode.LOOSEN
    # The ground pushing the object up reverses the shear: as large, but it releases.
    forces[:, 0, 0] = -0.08
    out = step(watching, _inputs(element_forces=forces, sample=1.0,
                                 arm_command=ArmCommand.START_RELEASE), config, THETA, PHI)
    assert out.mode == FingerMode.LOOSEN
    # ... judged once per new sample
    out = step(watching, _inputs(element_forces=forces, sample=watching.last_sample,
                                 arm_command=ArmCommand.START_RELEASE), config, THETA, PHI)
    assert out.mode == FingerMode.RELEASE_WATCH


def test_the_default_release_ignores_the_load_and_the_hand_height():
    state = _state(FingerMode.RELEASE_WATCH, x_AG_at_grasp=0.220,
                   release_reference=np.array([10.0, 10.0]))
    out = _step(state, p_AG_FG=np.array([0.23, 0.25, -0.1]), sample=1.0)
    assert out.mode == FingerMode.RELEASE_WATCH


def test_fixed_grip_skips_classification_and_repushes_at_vp_to_its_force():
    config = _config(grip="fixed", fixed_grip_force=1.2)
    out = step(_state(FingerMode.GRASP), _inputs(element_forces=_forces(0.06, 0.0),
                                                 sample=1.0), config, THETA, PHI)
    assert out.mode == FingerMode.REPUSH and not out.classify_request
    # A soft class and ratio 0.25 would stop at F1 = 0.5 N, at v_p x 0.25: fixed ignores it.
    state = _steady(FingerMode.REPUSH, (0.9, 0.9))
    out = step(state, _inputs(element_forces=_forces(0.9, 0.9), stiffness_class=SOFT,
                              velocity_ratio=0.25), config, THETA, PHI)
    assert out.mode == FingerMode.REPUSH
    np.testing.assert_allclose(out.fingertip_x_FG - state.fingertip_x_FG,
                               [-0.002 * DT, 0.002 * DT], atol=1e-15)
    state = _steady(FingerMode.REPUSH, (1.2, 1.25))
    out = step(state, _inputs(element_forces=_forces(1.2, 1.25)), config, THETA, PHI)
    assert out.mode == FingerMode.HOLD


@pytest.mark.parametrize("mode", [FingerMode.HOLD, FingerMode.RELEASE_WATCH])
def test_fixed_grip_does_not_repush_on_slip_or_margin(mode):
    config = _config(grip="fixed")
    forces = _forces(1.2, 1.2)
    forces[0, 0, :2] = (0.6, 0.0)  # far short of the shear margin
    displacements = _slip(+SLIP)
    state = _state(mode, last_sample=0.0)
    out = step(state, _inputs(element_forces=forces, displacements=displacements,
                              sample=1.0, velocity_ratio=1.0), config, THETA, PHI)
    assert out.mode == mode and out.repush_remaining == 0.0
    np.testing.assert_array_equal(out.fingertip_x_FG, state.fingertip_x_FG)
    # The classified grip does.
    out = step(state, _inputs(element_forces=forces, displacements=displacements,
                              sample=1.0, velocity_ratio=1.0), CONFIG, THETA, PHI)
    assert np.any(out.fingertip_x_FG != state.fingertip_x_FG)


def test_fixed_grip_tops_up_to_its_force_in_hold():
    config = _config(grip="fixed")
    out = step(_state(FingerMode.HOLD, last_sample=0.0),
               _inputs(element_forces=_forces(1.1, 1.3), sample=1.0), config, THETA, PHI)
    assert out.repush_remaining > 0.0


def test_system_known_height_release_reads_the_hand_port():
    """RELEASE_WATCH -> LOOSEN through the p_AG_FG port, one update."""
    system = FingerController(THETA, PHI, _config(release="known_height"))
    simulator = Simulator(system)
    context = simulator.get_mutable_context()
    for k in (1, 2):
        system.GetInputPort(f"finger{k}_element_forces").FixValue(
            context, _forces(0.6, 0.6)[k - 1].ravel())
        system.GetInputPort(f"finger{k}_displacements").FixValue(context, np.zeros(2 * N))
    for name, value in dict(sensor_sample=[0.0], stiffness_class=[SOFT],
                            velocity_ratio=[0.25], arm_command=[ArmCommand.START_RELEASE],
                            R_AG_FG=R_AG_FG.ravel(), finger_joint_angles=GRASP_Q.ravel(),
                            p_AG_FG=[0.2, 0.25, -0.1]).items():
        system.GetInputPort(name).FixValue(context, value)
    system.set_step_state(context, dc.replace(system.get_step_state(context),
                                              mode=FingerMode.RELEASE_WATCH,
                                              x_AG_at_grasp=0.22))
    simulator.AdvanceTo(0.0)
    assert system.GetOutputPort("mode").Eval(context)[0] == FingerMode.LOOSEN


# ---------------------------------------------------------------------------------------
# The robust rules (force_limit=predicted, carry_contact=set_down) in the state machine.

PREDICTED = _config(force_limit="predicted")


def test_the_robust_rules_are_the_default_and_paper_turns_each_off():
    default = FingerControllerConfig()
    assert (default.force_limit, default.carry_contact, default.grip, default.too_heavy,
            default.grip_lost) == ("predicted", "raise", "adaptive", "set_down", "stop")
    paper = FingerControllerConfig(**PAPER_RULES)
    assert all(getattr(paper, k) != getattr(default, k) for k in PAPER_RULES)


def test_the_robust_rule_settings_are_validated_by_name():
    with pytest.raises(ValueError,
                       match="force_limit' must be one of 'measured', 'predicted'"):
        FingerControllerConfig(force_limit="true")
    with pytest.raises(ValueError,
                       match="carry_contact' must be one of 'ignore', 'stop', 'raise'"):
        FingerControllerConfig(carry_contact="set_down")
    with pytest.raises(ValueError, match=r"force_slowdown_band' must be a number within "
                                         r"\(0, 10\] N, got 0.0"):
        FingerControllerConfig(force_slowdown_band=0.0)


def test_predicted_limit_slows_the_repush_near_F2():
    # Finger 1 rose 0.95 -> 1.05 N: predicted 1.25 N, past the firm target 1.2 N (the
    # papers' one-sample extrapolation, 1.15 N, is not), so it stops; finger 2 rose
    # 0.3 -> 0.5 N: predicted 0.9 N, below the band, full speed.
    state = _state(FingerMode.REPUSH, last_sample=0.0,
                   sample_forces=np.array([0.95, 0.3]))
    out = step(state, _inputs(element_forces=_forces(1.05, 0.5), sample=1.0,
                              stiffness_class=HARD, velocity_ratio=1.0), PREDICTED,
               THETA, PHI)
    closed = (state.fingertip_x_FG - out.fingertip_x_FG) * [1, -1]
    np.testing.assert_allclose(closed, [0.0, CONFIG.repush_speed * DT], rtol=1e-12)
    # Closing in GRASP with a steep rise toward F2: 1.2 -> 1.35 N predicts 1.65 N, a
    # quarter of the band left, so a quarter of v0.
    state = _state(FingerMode.GRASP, last_sample=0.0, sample_forces=np.array([1.2, 0.0]))
    out = step(state, _inputs(element_forces=_forces(1.35, 0.0), sample=1.0), PREDICTED,
               THETA, PHI)
    closed = (state.fingertip_x_FG - out.fingertip_x_FG) * [1, -1]
    np.testing.assert_allclose(closed, np.array([0.25, 1.0]) * CONFIG.grasp_speed * DT,
                               rtol=1e-9)


@pytest.mark.parametrize("mode", [FingerMode.REPUSH, FingerMode.HOLD,
                                  FingerMode.RELEASE_WATCH])
def test_predicted_limit_opens_rather_than_pass_F2(mode):
    """1.5 -> 1.7 N predicts 1.9 N > F2 a sample ahead: that finger opens, no emergency
    stop; finger 2, 1.2 -> 1.45 N, would pass F2 only two samples ahead: it holds."""
    state = _state(mode, last_sample=0.0, sample_forces=np.array([1.5, 1.2]),
                   repush_remaining=1e-4)
    out = step(state, _inputs(element_forces=_forces(1.7, 1.45), sample=1.0,
                              stiffness_class=HARD, velocity_ratio=1.0), PREDICTED,
               THETA, PHI)
    assert out.mode == (FingerMode.HOLD if mode == FingerMode.REPUSH else mode)
    opened = (out.fingertip_x_FG - state.fingertip_x_FG) * [1, -1]
    np.testing.assert_allclose(opened[0], CONFIG.loosen_speed * DT, rtol=1e-12)
    assert opened[1] <= 0.0
    # The same forces with the papers' limit: no opening (measured 1.7 N < F2).
    paper = step(state, _inputs(element_forces=_forces(1.7, 1.0), sample=1.0,
                                stiffness_class=HARD, velocity_ratio=1.0), CONFIG,
                 THETA, PHI)
    assert ((paper.fingertip_x_FG - state.fingertip_x_FG) * [1, -1])[0] <= 0.0


def test_predicted_limit_starts_no_hold_repush_whose_prediction_is_high():
    # Measured 1.3 N < hold_max_force 1.4 N, but rising 0.1 N a sample: predicted 1.5 N.
    state = _state(FingerMode.HOLD, last_sample=0.0, sample_forces=np.array([1.2, 1.2]))
    inputs = _inputs(element_forces=_forces(1.3, 1.3), displacements=_slip(+SLIP),
                     sample=1.0, velocity_ratio=1.0)
    assert step(state, inputs, PREDICTED, THETA, PHI).repush_remaining == 0.0
    assert step(state, inputs, CONFIG, THETA, PHI).repush_remaining > 0.0


STOP = _config(carry_contact="stop", carry_contact_samples=1)


def _both_slip(x_AG):
    return _slip(x_AG, 1) + _slip(x_AG, 2)


def test_carry_contact_blocks_holding_and_tells_the_arm():
    # The hand has risen 30 mm since the grasp (x_AG is down), past the 20 mm clearance.
    state = _state(FingerMode.HOLD, last_sample=0.0, x_AG_at_grasp=0.25)
    out = step(state, _inputs(displacements=_both_slip(-SLIP), sample=1.0), STOP,
               THETA, PHI)
    assert out.mode == FingerMode.CARRY_CONTACT
    assert out.status == FingerStatus.CARRY_CONTACT
    np.testing.assert_array_equal(out.fingertip_x_FG, state.fingertip_x_FG)
    # Final: the descent's command and slip do not release it.
    out = step(out, _inputs(displacements=_both_slip(-SLIP), sample=2.0,
                            arm_command=ArmCommand.START_RELEASE), STOP, THETA, PHI)
    assert out.mode == FingerMode.CARRY_CONTACT
    np.testing.assert_array_equal(out.fingertip_x_FG, state.fingertip_x_FG)


@pytest.mark.parametrize("config, command, moved, x_AG_at_grasp", [
    (CONFIG, ArmCommand.NONE, False, 0.25),          # the papers' rule ignores it
    (STOP, ArmCommand.START_GRASP, False, 0.25),  # not carrying yet
    (STOP, ArmCommand.NONE, True, 0.25),         # the fingers' own push: not contact
    (STOP, ArmCommand.NONE, "before", 0.25),     # the patch relaxing from that push
    (STOP, ArmCommand.NONE, False, 0.235)])      # risen 15 mm: leaving its floor
def test_carry_contact_needs_the_rule_a_carry_and_a_relaxed_sample(config, command, moved,
                                                                   x_AG_at_grasp):
    state = _state(FingerMode.HOLD, last_sample=0.0, moved=moved is True,
                   moved_before=moved == "before", x_AG_at_grasp=x_AG_at_grasp)
    out = step(state, _inputs(displacements=_both_slip(-SLIP), sample=1.0,
                              arm_command=command), config, THETA, PHI)
    assert out.mode == FingerMode.HOLD


@pytest.mark.parametrize("config, x_AG, x_AG_at_grasp, repushes", [
    (STOP, -SLIP, 0.25, False),   # carried clear: not falling, the next sample stays relaxed
    (STOP, +SLIP, 0.25, True),    # sliding out of the grip: re-push
    (STOP, -SLIP, 0.235, True),   # risen 15 mm: still leaving its floor
    (CONFIG, -SLIP, 0.25, True)])  # the papers' hold: any slip re-pushes
def test_while_carried_clear_only_slip_out_of_the_grip_repushes(config, x_AG, x_AG_at_grasp,
                                                               repushes):
    # One finger's slip: no carry contact (that needs both), only the hold's re-push.
    state = _state(FingerMode.HOLD, last_sample=0.0, x_AG_at_grasp=x_AG_at_grasp)
    out = step(state, _inputs(displacements=_slip(x_AG), sample=1.0), config, THETA, PHI)
    assert out.mode == FingerMode.HOLD
    assert bool(out.repush_remaining > 0.0) is repushes


# Pivot regrasp (the default): the offset of the centre of mass from the shear's moment.
# As in the transfer, the pinch axis is y_AG: the fingers' poles face -y_AG and +y_AG.
R_AG_FG_PINCH_Y = frames.R_x(np.pi / 2) @ R_AG_FG


def _hanging_forces(offset, weight=0.37, F=1.4):
    """Element forces (2, N, 3) of an object hanging `offset` m along z_AG off the pinch:
    each finger carries half the weight as shear along x_AG at its pole, and the torque
    m g d as a torsion about its pole axis, split in two, on its first ring."""
    from tactile_drake.sensor.dome import rotation_S_E
    R_S_E = rotation_S_E(THETA, PHI)
    forces = _forces(F, F)
    ring = slice(1, 9)
    radius = geo.DOME_RADIUS * np.sin(THETA[1])
    for k, finger in enumerate(geo.FINGER_NAMES):
        R_AG_S = R_AG_FG_PINCH_Y @ frames.R_FG_S(*geo.FINGER_MOUNT_ANGLES[finger],
                                                 *GRASP_Q[k])
        assert abs(abs((R_AG_S @ [0, 0, 1.0])[1]) - 1) < 1e-12
        f_S = np.zeros((N, 3))
        f_S[0] = R_AG_S.T @ [weight / 2, 0.0, 0.0]
        # The torsion about z_S that is +offset*W/2 about y_AG.
        tau = offset * weight / 2 * np.sign((R_AG_S @ [0, 0, 1.0])[1])
        tangent = np.stack([-np.sin(PHI[ring]), np.cos(PHI[ring]), 0 * PHI[ring]], -1)
        f_S[ring] = tau / (8 * radius) * tangent
        forces[k, :, 0] = np.einsum("ij,ij->i", f_S, R_S_E[:, :, 0])
        forces[k, :, 1] = np.einsum("ij,ij->i", f_S, R_S_E[:, :, 1])
    return forces


def test_the_shear_wrench_reads_the_hanging_objects_offset():
    from tactile_drake.control.finger_controller import (element_positions_S,
                                                         grip_shear_wrench_AG)
    from tactile_drake.control.finger_rules import centre_of_mass_offset
    for offset in (0.008, -0.005, 0.0):
        moment, force = grip_shear_wrench_AG(_hanging_forces(offset), THETA, PHI,
                                             element_positions_S(THETA, PHI), GRASP_Q,
                                             R_AG_FG_PINCH_Y)
        np.testing.assert_allclose(force, [0.37, 0.0, 0.0], atol=1e-12)
        assert centre_of_mass_offset(moment, force, 0.02) == pytest.approx(offset, abs=1e-9)


LIFTING = dict(x_AG_at_grasp=0.226)  # the commanded hand (x_AG 0.22) has risen 6 mm


def _pinch_step(state, config=CONFIG, **kwargs):
    return step(state, _inputs(R_AG_FG=R_AG_FG_PINCH_Y, **kwargs), config, THETA, PHI)


def test_a_grasp_off_the_centre_of_mass_is_set_down_and_moved_toward_it():
    state = _state(FingerMode.HOLD, last_sample=0.0, **LIFTING)
    out = _pinch_step(state, element_forces=_hanging_forces(0.008), sample=1.0)
    assert out.mode == FingerMode.HOLD  # one reading: not yet
    assert out.offset_before == pytest.approx(0.008)
    out = _pinch_step(out, element_forces=_hanging_forces(0.008), sample=2.0)
    assert out.mode == FingerMode.PIVOT_HOLD and out.status == FingerStatus.PIVOTING
    assert out.pending_shift == pytest.approx(0.008 * CONFIG.regrasp_shift_gain)
    assert out.grasp_offset_z_AG == 0.0  # the arm sets it down where it was grasped
    held = out.fingertip_x_FG
    out = _pinch_step(out, element_forces=_hanging_forces(0.008), sample=2.0)
    np.testing.assert_array_equal(out.fingertip_x_FG, held)  # holds while lowered
    # Down where it was grasped: open by regrasp_open_distance, then move the grasp.
    out = _pinch_step(out, element_forces=_hanging_forces(0.0), sample=2.0,
                arm_command=ArmCommand.REGRASP)
    assert out.mode == FingerMode.REGRASP_OPEN and out.status == FingerStatus.PIVOTING
    ticks = 0
    while out.mode == FingerMode.REGRASP_OPEN:
        out = _pinch_step(out, sample=2.0, arm_command=ArmCommand.REGRASP)
        ticks += 1
    # (the tick that entered REGRASP_OPEN opened the first step)
    assert ticks + 1 == round(CONFIG.regrasp_open_distance / (CONFIG.loosen_speed * DT))
    np.testing.assert_allclose(out.fingertip_x_FG - held,
                               [CONFIG.regrasp_open_distance,
                                -CONFIG.regrasp_open_distance], atol=1e-12)
    assert out.status == FingerStatus.REGRASP_OPENED
    assert out.regrasps == 1
    assert out.grasp_offset_z_AG == pytest.approx(0.008 * CONFIG.regrasp_shift_gain)
    out = _pinch_step(out, sample=2.0)  # the arm moves the hand
    assert out.mode == FingerMode.REGRASP_OPENED
    out = _pinch_step(out, sample=2.0, arm_command=ArmCommand.START_GRASP)
    assert out.mode == FingerMode.GRASP and np.isnan(out.offset_before)


def test_the_offset_is_read_while_the_hold_re_pushes_on_every_other_sample():
    # Settled samples right after a re-pushing interval (moved_before) still count: a
    # turning object slips, and the hold re-pushes on every other sample.
    state = _state(FingerMode.HOLD, last_sample=0.0, moved_before=True, **LIFTING)
    out = _pinch_step(state, element_forces=_hanging_forces(0.008), sample=1.0)
    out = _pinch_step(dc.replace(out, moved_before=True),
                      element_forces=_hanging_forces(0.008), sample=2.0)
    assert out.mode == FingerMode.PIVOT_HOLD


def test_a_set_down_opens_as_soon_as_the_floor_takes_the_object():
    # Once the arm's turn to lowering has settled (set_down_settle_samples).
    state = _state(FingerMode.PIVOT_HOLD, last_sample=0.0, pending_shift=0.007,
                   sample_forces=np.array([1.4, 1.4]),
                   watch_samples=CONFIG.set_down_settle_samples - 1)
    out = _pinch_step(state, element_forces=_forces(1.5, 1.4), sample=1.0)
    assert out.mode == FingerMode.REGRASP_OPEN


@pytest.mark.parametrize("change", [
    dict(config=dc.replace(CONFIG, pivot="ignore")),  # the papers' rule
    dict(offset=0.002),                                # within pivot_offset
    dict(state=dict(x_AG_at_grasp=0.221)),            # risen 1 mm: still on its floor
    dict(state=dict(x_AG_at_grasp=0.24)),             # risen 20 mm: carried on
    dict(state=dict(regrasps=CONFIG.max_regrasps)),   # no re-grasps left
    dict(state=dict(moved=True)),                     # a sample the fingers moved in
    dict(command=ArmCommand.START_GRASP)])            # not lifting
def test_the_pivot_needs_its_rule_a_lift_an_offset_and_still_samples(change):
    config = change.get("config", CONFIG)
    state = _state(FingerMode.HOLD, last_sample=0.0,
                   **{**LIFTING, **change.get("state", {})})
    forces = _hanging_forces(change.get("offset", 0.008))
    command = change.get("command", ArmCommand.NONE)
    for sample in (1.0, 2.0, 3.0):
        state = dc.replace(state, moved=change.get("state", {}).get("moved", False))
        state = _pinch_step(state, config, element_forces=forces, sample=sample,
                            arm_command=command)
        assert state.mode == FingerMode.HOLD


def test_the_default_watch_lets_the_carrys_stop_ring_out_before_it_releases():
    config = dc.replace(CONFIG, release_settle_samples=5)
    state = _state(FingerMode.RELEASE_WATCH, last_sample=0.0)
    for sample in (1.0, 2.0, 3.0, 4.0):  # -x_AG slip on each: the grip rings
        state = step(state, _inputs(displacements=_slip(-SLIP), sample=sample,
                                    arm_command=ArmCommand.START_RELEASE), config, THETA, PHI)
        assert state.mode == FingerMode.RELEASE_WATCH and state.watch_samples == sample
    state = step(state, _inputs(displacements=_slip(-SLIP), sample=5.0,
                                arm_command=ArmCommand.START_RELEASE), config, THETA, PHI)
    assert state.mode == FingerMode.LOOSEN


def test_every_mode_has_one_handler_and_one_status():
    assert set(HANDLERS) == set(FingerMode) == set(MODE_STATUS)
