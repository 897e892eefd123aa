"""The finger and arm rules for unknown objects, each on fixed inputs: the adaptive grip
(its grasp force, the margin on the weight the shear carries, the verdict on sliding,
the cap), too heavy (set down, let go), a vanishing grip, the carry that goes over what
it meets, and F2 kept with a margin for the reading."""

import dataclasses as dc

import numpy as np
import pytest

from tactile_drake.arm import frames
from tactile_drake.arm import geometry as geo
from tactile_drake.control import finger_rules as rules
from tactile_drake.control.arm_trajectory import (PAPER_CARRY, PHASE_COMMAND, ArmPhase,
                                                  ArmTrajectoryConfig, CarryRaise, arm_step)
from tactile_drake.control.finger_controller import (FingerControllerConfig, FingerMode,
                                                     MIN_STEP_SHARE, PAPER_RULES,
                                                     contact_offsets_AG,
                                                     element_positions_S, step)
from tactile_drake.control.handshake import ArmCommand, FingerStatus

from test_control_finger_controller import (CONFIG, GRASP_Q, HARD, N, PHI, R_AG_FG_PINCH_Y,
                                            SLIP, SOFT, THETA, _both_slip, _forces, _hanging_forces,
                                            _inputs, _slip, _state)

DEFAULT = FingerControllerConfig()
ADAPTIVE = dc.replace(CONFIG, grip="adaptive", too_heavy="set_down", grip_lost="stop")
LIFTED_6MM = dict(x_AG_at_grasp=0.226)  # the commanded hand (x_AG 0.22) has risen 6 mm
ARM = ArmTrajectoryConfig(**PAPER_CARRY)  # Table 1's carry: the raises alone


def _pinch(state, config=ADAPTIVE, **kwargs):
    return step(state, _inputs(R_AG_FG=R_AG_FG_PINCH_Y, **kwargs), config, THETA, PHI)


# --- finger_rules: the pure decisions --------------------------------------------------

def test_the_adaptive_setpoint_is_one_force_for_every_class():
    assert rules.grip_setpoint("adaptive", 0.5, 1.2, 0.25, 0.8) == (0.8, 0.25)
    assert rules.grip_setpoint("adaptive", 1.2, 1.2, 1.25, 0.8) == (0.8, 1.25)
    assert rules.repushes_on_slip("adaptive")


@pytest.mark.parametrize("force, load, expected", [
    (2.2, 0.80, False),   # the load stayed at the weight: held
    (2.2, 0.82, False),   # less than half of mu's share of the rise: held
    (2.2, 0.88, True),    # the load rose as mu x the force: sliding
    (2.2, 0.85, True),    # half of mu's share of the rise is enough
    (2.04, 0.85, None),   # the force rose 0.04 N: too little to tell
    (2.1, 0.82, False)])  # mu's share, but within the load reading's noise: held
def test_contact_slides_when_the_load_follows_the_force(force, load, expected):
    # Before: 2.0 N carrying 0.8 N (share 0.4); after: the force 0.2 N higher.
    assert rules.contact_slides(force, load, 2.0, 0.8, 0.05, 0.5, 0.03) is expected


def test_a_grip_carrying_no_load_does_not_slide():
    # Nothing carried before or after the step (a scripted world without shear): held.
    assert rules.contact_slides(2.2, 0.0, 2.0, 0.0, 0.05, 0.5, 0.03) is False
    assert rules.contact_slides(2.2, 0.05, 2.0, 0.0, 0.05, 0.5, 0.03) is True
    assert rules.contact_slides(2.2, 0.02, 2.0, 0.0, 0.05, 0.5, 0.03) is False


def test_the_step_scale_and_too_heavy_at_the_cap():
    assert rules.step_scale([0.6, 0.9], 1.5, 0.6) == 1.0
    assert rules.step_scale([1.2, 1.0], 1.5, 0.6) == pytest.approx(0.5)
    assert rules.step_scale([1.6, 1.0], 1.5, 0.6) == 0.0
    assert rules.too_heavy(True, [1.42, 1.3], 1.5, 0.1, True)
    assert not rules.too_heavy(True, [1.38, 1.3], 1.5, 0.1, True)  # room left
    assert not rules.too_heavy(False, [1.5, 1.5], 1.5, 0.1, True)  # held at the cap
    assert not rules.too_heavy(True, [1.5, 1.5], 1.5, 0.1, False)  # not carried


def test_a_grip_vanishes_when_either_finger_loses_its_contact():
    assert rules.grip_vanished([0.6, 0.04], 0.05)
    assert not rules.grip_vanished([0.6, 0.06], 0.05)


# --- the adaptive grip in the state machine --------------------------------------------

@pytest.mark.parametrize("stiffness_class, ratio", [(SOFT, 0.25), (HARD, 1.25)])
def test_the_adaptive_grasp_closes_every_object_to_one_force(stiffness_class, ratio):
    state = _state(FingerMode.REPUSH, last_sample=0.0, sample_forces=np.array([0.7, 0.7]))
    out = step(state, _inputs(element_forces=_forces(0.72, 0.72), sample=1.0,
                              stiffness_class=stiffness_class, velocity_ratio=ratio),
               ADAPTIVE, THETA, PHI)
    assert out.mode == FingerMode.REPUSH  # 0.74 N a sample ahead: short of 0.8 N
    closed = (state.fingertip_x_FG - out.fingertip_x_FG) * [1, -1]
    np.testing.assert_allclose(closed, CONFIG.repush_speed * ratio * CONFIG.period)
    out = step(state, _inputs(element_forces=_forces(0.85, 0.85), sample=1.0,
                              stiffness_class=stiffness_class, velocity_ratio=ratio),
               ADAPTIVE, THETA, PHI)
    assert out.mode == FingerMode.HOLD


def test_the_margin_reads_the_weight_the_shear_carries_once_lifted():
    # 1.0 N per finger carrying 1.0 N in all: short of the 2.5 x 0.5 N margin.
    forces = _hanging_forces(0.0, weight=1.0, F=1.0)
    state = _state(FingerMode.HOLD, last_sample=0.0, **LIFTED_6MM)
    out = _pinch(state, element_forces=forces, sample=1.0, stiffness_class=HARD,
                 velocity_ratio=1.25)
    assert out.repush_remaining > 0.0
    assert (out.probe_force, out.probe_load) == pytest.approx((2.0, 1.0))
    # Before the hand has risen adaptive_load_rise the shear is the floor's doing.
    on_floor = _state(FingerMode.HOLD, last_sample=0.0, x_AG_at_grasp=0.221)
    out = _pinch(on_floor, element_forces=forces, sample=1.0, stiffness_class=HARD,
                 velocity_ratio=1.25)
    assert out.repush_remaining == 0.0 and np.isnan(out.probe_force)


@pytest.mark.parametrize("load, sliding", [(0.9, False), (1.08, True)])
def test_a_re_push_verdict_tells_sliding_from_holding(load, sliding):
    """The step raised the force 2.0 -> 2.4 N: a held object's load stays at 0.9 N, a
    sliding one's follows mu F (share 0.45: 1.08 N)."""
    state = _state(FingerMode.HOLD, last_sample=0.0, probe_force=2.0, probe_load=0.9,
                   **LIFTED_6MM)
    out = _pinch(state, element_forces=_hanging_forces(0.0, weight=load, F=1.2),
                 sample=1.0, stiffness_class=HARD, velocity_ratio=1.25)
    assert out.sliding is sliding
    # Sliding asks for another step; a holding grip has its margin (1.2 >= 2.5 x 0.45 N).
    assert bool(out.repush_remaining > 0.0) is sliding


def test_adaptive_steps_shrink_toward_the_cap_and_stop_short_of_it():
    forces = _hanging_forces(0.0, weight=1.4, F=1.2)
    state = _state(FingerMode.HOLD, last_sample=0.0, sample_forces=np.array([1.2, 1.2]),
                   **LIFTED_6MM)
    out = _pinch(state, element_forces=forces, sample=1.0, stiffness_class=HARD,
                 velocity_ratio=1.25)
    band = (ADAPTIVE.grip_force_cap - 1.2) / ADAPTIVE.force_slowdown_band
    closed = (state.fingertip_x_FG - out.fingertip_x_FG)[0]
    assert closed + out.repush_remaining == pytest.approx(
        band * ADAPTIVE.hold_repush_distance)
    near = _hanging_forces(0.0, weight=1.4, F=ADAPTIVE.grip_force_cap - 0.05)
    state = dc.replace(state, sample_forces=np.full(2, ADAPTIVE.grip_force_cap - 0.05))
    out = _pinch(state, element_forces=near, sample=1.0, stiffness_class=HARD,
                 velocity_ratio=1.25)
    assert 0.05 / ADAPTIVE.force_slowdown_band < MIN_STEP_SHARE
    assert out.repush_remaining == 0.0
    np.testing.assert_array_equal(out.fingertip_x_FG, state.fingertip_x_FG)


# --- too heavy: set down, let go --------------------------------------------------------

def test_sliding_at_the_cap_while_lifted_is_too_heavy_and_is_let_go():
    at_cap = _hanging_forces(0.0, weight=1.4, F=1.45)
    state = _state(FingerMode.HOLD, last_sample=0.0, sliding=True,
                   sample_forces=np.array([1.45, 1.45]), **LIFTED_6MM)
    out = _pinch(state, element_forces=at_cap, sample=1.0, stiffness_class=HARD,
                 velocity_ratio=1.25)
    assert out.mode == FingerMode.TOO_HEAVY and out.status == FingerStatus.TOO_HEAVY
    held = out.fingertip_x_FG
    out = _pinch(out, element_forces=at_cap, sample=1.0)
    np.testing.assert_array_equal(out.fingertip_x_FG, held)  # held while set down
    out = _pinch(out, element_forces=at_cap, sample=1.0, arm_command=ArmCommand.REGRASP)
    assert out.mode == FingerMode.LET_GO and out.status == FingerStatus.TOO_HEAVY
    while out.mode == FingerMode.LET_GO:
        out = _pinch(out, sample=1.0, arm_command=ArmCommand.REGRASP)
    assert out.mode == FingerMode.GAVE_UP and out.status == FingerStatus.GAVE_UP
    np.testing.assert_allclose((out.fingertip_x_FG - held) * [1, -1],
                               ADAPTIVE.loosen_distance, atol=1e-12)
    assert _pinch(out, sample=2.0, arm_command=ArmCommand.START_GRASP).mode == \
        FingerMode.GAVE_UP  # final


@pytest.mark.parametrize("change", [
    dict(config=dc.replace(ADAPTIVE, too_heavy="ignore")),  # the papers'
    dict(x_AG_at_grasp=0.25),                               # carried clear: a surface
    dict(arm_command=ArmCommand.START_GRASP)])              # not carrying
def test_too_heavy_needs_its_rule_a_lift_and_a_carry(change):
    change = dict(change)
    config = change.pop("config", ADAPTIVE)
    command = change.pop("arm_command", ArmCommand.NONE)
    state = _state(FingerMode.HOLD, last_sample=0.0, sliding=True,
                   sample_forces=np.array([1.45, 1.45]), **{**LIFTED_6MM, **change})
    out = _pinch(state, config, element_forces=_hanging_forces(0.0, weight=1.4, F=1.45),
                 sample=1.0, stiffness_class=HARD, velocity_ratio=1.25,
                 arm_command=command)
    assert out.mode != FingerMode.TOO_HEAVY


# --- a vanishing grip --------------------------------------------------------------------

@pytest.mark.parametrize("mode, command", [(FingerMode.HOLD, ArmCommand.NONE),
                                           (FingerMode.RELEASE_WATCH,
                                            ArmCommand.START_RELEASE)])
def test_a_vanished_grip_stops_fingers_and_arm(mode, command):
    state = _state(mode, last_sample=0.0)
    out = step(state, _inputs(element_forces=_forces(0.5, 0.01), sample=1.0,
                              arm_command=command), ADAPTIVE, THETA, PHI)
    assert out.mode == FingerMode.GRIP_LOST and out.status == FingerStatus.GRIP_LOST
    np.testing.assert_array_equal(out.fingertip_x_FG, state.fingertip_x_FG)
    paper = step(state, _inputs(element_forces=_forces(0.5, 0.01), sample=1.0,
                                arm_command=command), CONFIG, THETA, PHI)
    assert paper.mode == mode  # the papers' rules go on


# --- the carry that goes over what it meets ----------------------------------------------

def test_a_carry_contact_on_two_relaxed_samples_raises_the_carry():
    config = dc.replace(ADAPTIVE, carry_contact="raise")
    held = _forces(0.8, 0.8)

    def tick(state, **kwargs):
        return step(state, _inputs(element_forces=held, **kwargs), config, THETA, PHI)

    state = _state(FingerMode.HOLD, last_sample=0.0, x_AG_at_grasp=0.25)
    out = tick(state, displacements=_both_slip(-SLIP), sample=1.0)
    assert out.mode == FingerMode.HOLD and out.contact_samples == 1  # one: a jolt
    out = tick(out, displacements=_both_slip(-SLIP), sample=2.0)
    assert out.mode == FingerMode.CARRY_RAISE and out.status == FingerStatus.CARRY_RAISE
    out = tick(out, sample=2.0)
    assert out.mode == FingerMode.CARRY_RAISE  # until the arm backs off
    out = tick(out, sample=2.0, arm_command=ArmCommand.AVOID)
    assert out.mode == FingerMode.HOLD and out.contact_samples == 0
    # A sample without the contact in between starts the count again.
    out = tick(state, displacements=_both_slip(-SLIP), sample=1.0)
    out = tick(out, sample=2.0)
    assert out.contact_samples == 0


def test_the_arm_backs_off_raises_and_carries_on_raised():
    p = np.array(ARM.p_AG_A, float)
    phase, p1, carry = arm_step(ArmPhase.MOVE4, p, FingerStatus.CARRY_RAISE, ARM)
    assert phase == ArmPhase.BACK_OFF and PHASE_COMMAND[phase] == ArmCommand.AVOID
    ahead = np.subtract(ARM.p_AG_B, p)
    np.testing.assert_allclose(carry.target, p - ARM.carry_back_off * ahead
                               / np.linalg.norm(ahead))
    while phase == ArmPhase.BACK_OFF:
        phase, p1, carry = arm_step(phase, p1, FingerStatus.GRASPING_ENDED, ARM,
                                    carry=carry)
    assert phase == ArmPhase.RAISE and PHASE_COMMAND[phase] == ArmCommand.AVOID
    while phase == ArmPhase.RAISE:
        phase, p2, carry = arm_step(phase, p1, FingerStatus.GRASPING_ENDED, ARM,
                                    carry=carry)
        p1 = p2
    assert phase == ArmPhase.MOVE4 and carry.raised == ARM.carry_raise_step
    while phase == ArmPhase.MOVE4:
        phase, p1, carry = arm_step(phase, p1, FingerStatus.GRASPING_ENDED, ARM,
                                    carry=carry)
    np.testing.assert_allclose(p1, np.subtract(ARM.p_AG_B, [ARM.carry_raise_step, 0, 0]))
    # The return after the release goes back to B raised too.
    assert ARM.motion(ArmPhase.MOVE6, carry=carry)[0][0] == pytest.approx(
        ARM.p_AG_B[0] - ARM.carry_raise_step)


def test_a_raise_past_the_arms_limit_halts_holding():
    carry = CarryRaise(raised=ARM.max_carry_raise)
    p = np.array(ARM.p_AG_A, float)
    phase, p1, _ = arm_step(ArmPhase.MOVE4, p, FingerStatus.CARRY_RAISE, ARM, carry=carry)
    assert phase == ArmPhase.HALTED and np.array_equal(p1, p)


@pytest.mark.parametrize("status", [FingerStatus.GRIP_LOST, FingerStatus.GAVE_UP])
def test_a_lost_or_given_up_object_halts_the_arm(status):
    p = np.array(ARM.p_AG_B, float)
    assert arm_step(ArmPhase.MOVE5, p, status, ARM)[:2] == (ArmPhase.HALTED, p)


def test_a_too_heavy_object_is_set_down_where_it_was_grasped():
    lifted = np.asarray(ARM.p_AG_grasp) + [-0.004, 0.0, 0.0]
    phase, p, _ = arm_step(ArmPhase.MOVE3, lifted, FingerStatus.TOO_HEAVY, ARM)
    assert phase == ArmPhase.SET_DOWN
    while phase == ArmPhase.SET_DOWN:
        phase, p, _ = arm_step(phase, p, FingerStatus.TOO_HEAVY, ARM)
    assert phase == ArmPhase.REGRASP_OPEN and PHASE_COMMAND[phase] == ArmCommand.REGRASP
    np.testing.assert_allclose(p, ARM.p_AG_grasp)


# --- an object turning over the pinch: grasped again higher ------------------------------

TURNING = dc.replace(ADAPTIVE, turning="regrasp_higher")


def _carry(state, offsets, config=TURNING, **kwargs):
    """HOLD on still samples 1, 2, ... of an object hanging offsets[i] m off the pinch."""
    for sample, offset in enumerate(offsets, start=1):
        state = _pinch(state, config, element_forces=_hanging_forces(offset), sample=sample,
                       stiffness_class=HARD, velocity_ratio=1.25, **kwargs)
    return state


def test_an_object_turning_over_the_pinch_is_set_down_and_grasped_higher():
    state = _state(FingerMode.HOLD, last_sample=0.0, **LIFTED_6MM)
    # The weight's torque 0.37 N x the offset: 1.85e-4 N m, then 1.7e-4 and 2.0e-4 more.
    out = _carry(state, [0.0005])
    assert out.mode == FingerMode.HOLD
    assert out.turning_reference == pytest.approx(0.0005 * 0.37)
    out = _carry(state, [0.0005, 0.00096])
    assert out.mode == FingerMode.HOLD and out.turning_count == 1  # one sample: not yet
    out = _carry(state, [0.0005, 0.00096, 0.00105])
    assert out.mode == FingerMode.PIVOT_HOLD and out.status == FingerStatus.PIVOTING
    assert out.pending_rise == -TURNING.turning_shift and out.pending_shift == 0.0
    held = out.fingertip_x_FG
    out = _pinch(out, TURNING, element_forces=_hanging_forces(0.0011), sample=3.0)
    np.testing.assert_array_equal(out.fingertip_x_FG, held)  # held while set down
    out = _pinch(out, TURNING, sample=3.0, arm_command=ArmCommand.REGRASP)
    while out.mode == FingerMode.REGRASP_OPEN:
        out = _pinch(out, TURNING, sample=3.0, arm_command=ArmCommand.REGRASP)
    assert out.mode == FingerMode.REGRASP_OPENED and out.regrasps == 1
    # The grasp point moves up (-x_AG) by turning_shift, not along the faces.
    assert (out.grasp_offset_x_AG, out.grasp_offset_z_AG, out.pending_rise) == (
        -TURNING.turning_shift, 0.0, 0.0)
    out = _pinch(out, TURNING, sample=3.0, arm_command=ArmCommand.START_GRASP)
    assert out.mode == FingerMode.GRASP and np.isnan(out.turning_reference)


@pytest.mark.parametrize("change", [
    dict(config=ADAPTIVE),                                 # turning ignore (the papers')
    dict(offsets=[0.0008, 0.0005, 0.0003]),               # swinging under the pinch
    dict(offsets=[0.0005, 0.0008, 0.0008]),               # grown 1.1e-4 N m, < 1.5e-4
    dict(offsets=[0.0005, 0.001, 0.0005, 0.001]),         # not on two samples in a row
    dict(state=dict(grasp_offset_x_AG=-0.02)),            # already grasped higher
    dict(state=dict(turning_undone=True)),                # raised once, nothing there
    dict(state=dict(regrasps=DEFAULT.max_regrasps)),      # no re-grasps left
    dict(state=dict(x_AG_at_grasp=0.221)),                # risen 1 mm: on its floor
    dict(state=dict(x_AG_at_grasp=0.255)),                # risen 35 mm: carried to B
    dict(arm_command=ArmCommand.START_RELEASE)])          # descending: not carried
def test_turning_needs_its_rule_a_carry_and_an_offset_growing_on_two_samples(change):
    config = change.get("config", TURNING)
    state = _state(FingerMode.HOLD, last_sample=0.0,
                   **{**LIFTED_6MM, **change.get("state", {})})
    out = _carry(state, change.get("offsets", [0.0005, 0.001, 0.0011]), config,
                 arm_command=change.get("arm_command", ArmCommand.NONE))
    assert out.mode in (FingerMode.HOLD, FingerMode.RELEASE_WATCH)


@pytest.mark.parametrize("offsets, rule", [
    ([0.0005, 0.001, 0.0011], "turning"),  # the weight's torque grows over the pinch
    ([0.008, 0.008, 0.008], "pivot")])     # beyond pivot_offset on two samples
def test_out_of_regrasps_an_object_still_turning_is_set_down_and_let_go(offsets, rule):
    config = dc.replace(TURNING, out_of_regrasps="set_down")
    state = _state(FingerMode.HOLD, last_sample=0.0, regrasps=config.max_regrasps,
                   **LIFTED_6MM)
    out = _carry(state, offsets, config)
    assert out.mode == FingerMode.UNHOLDABLE and out.status == FingerStatus.TOO_HEAVY
    held = out.fingertip_x_FG
    out = _pinch(out, config, element_forces=_hanging_forces(0.0011), sample=4.0)
    np.testing.assert_array_equal(out.fingertip_x_FG, held)  # held while set down
    out = _pinch(out, config, sample=4.0, arm_command=ArmCommand.REGRASP)
    assert out.mode == FingerMode.LET_GO and out.regrasps == config.max_regrasps
    while out.mode == FingerMode.LET_GO:
        out = _pinch(out, config, sample=4.0, arm_command=ArmCommand.REGRASP)
    assert out.mode == FingerMode.GAVE_UP and out.status == FingerStatus.GAVE_UP
    # carry_on (the papers' and the earlier default): nothing is read, the lift goes on.
    out = _carry(state, offsets, dc.replace(config, out_of_regrasps="carry_on"))
    assert out.mode == FingerMode.HOLD


def test_with_a_regrasp_left_out_of_regrasps_changes_nothing():
    config = dc.replace(TURNING, out_of_regrasps="set_down")
    state = _state(FingerMode.HOLD, last_sample=0.0, regrasps=config.max_regrasps - 1,
                   **LIFTED_6MM)
    assert _carry(state, [0.0005, 0.001, 0.0011], config).mode == FingerMode.PIVOT_HOLD


def test_a_set_down_from_high_up_waits_to_be_near_the_floor_before_it_feels_it():
    # The arm's turn from lifting to lowering jolts the grip: a force step on a still
    # sample, 20 mm above the floor. Within pivot_max_rise of the grasp it is the floor.
    jolt = dict(element_forces=_forces(1.5, 1.4), sample=1.0)
    high = _state(FingerMode.PIVOT_HOLD, last_sample=0.0, pending_rise=-0.02,
                  sample_forces=np.array([1.4, 1.4]), x_AG_at_grasp=0.24,
                  watch_samples=DEFAULT.set_down_settle_samples - 1)  # settled
    assert _pinch(high, TURNING, **jolt).mode == FingerMode.PIVOT_HOLD
    near = dc.replace(high, x_AG_at_grasp=0.226)
    assert _pinch(near, TURNING, **jolt).mode == FingerMode.REGRASP_OPEN
    # Without the turning rule, as before it: a pivot's set-down starts within the rise.
    assert _pinch(high, ADAPTIVE, **jolt).mode == FingerMode.REGRASP_OPEN


def test_the_watch_re_pushes_a_grip_creeping_open_while_it_carries_the_weight():
    # 1.0 N per finger carrying 1.0 N: short of 2.5 x 0.5 N; the sliding shows no slip.
    state = _state(FingerMode.RELEASE_WATCH, last_sample=0.0)
    watch = dict(sample=1.0, arm_command=ArmCommand.START_RELEASE, stiffness_class=HARD,
                 velocity_ratio=1.25)
    out = _pinch(state, element_forces=_hanging_forces(0.0, weight=1.0, F=1.0), **watch)
    assert out.mode == FingerMode.RELEASE_WATCH and out.repush_remaining > 0.0
    # The ground taking the weight lowers the load: no re-push, the release may come.
    out = _pinch(state, element_forces=_hanging_forces(0.0, weight=0.2, F=1.0), **watch)
    assert out.repush_remaining == 0.0
    # The papers' grip re-pushes in the watch on slip out of the grip only.
    papers = dc.replace(ADAPTIVE, grip="classified")
    out = _pinch(state, papers, element_forces=_hanging_forces(0.0, weight=1.0, F=1.4),
                 **watch)
    assert out.repush_remaining == 0.0


def test_the_watch_releases_on_both_fingers_slip_toward_minus_x_AG():
    config = dc.replace(ADAPTIVE, release_fingers="both")
    state = _state(FingerMode.RELEASE_WATCH, last_sample=0.0)
    one = _pinch(state, config, displacements=_slip(-SLIP), sample=1.0,
                 element_forces=_forces(1.0, 1.0), arm_command=ArmCommand.START_RELEASE)
    assert one.mode == FingerMode.RELEASE_WATCH
    both = _pinch(state, config, displacements=_both_slip(-SLIP), sample=1.0,
                  element_forces=_forces(1.0, 1.0), arm_command=ArmCommand.START_RELEASE)
    assert both.mode == FingerMode.LOOSEN
    papers = _pinch(state, ADAPTIVE, displacements=_slip(-SLIP), sample=1.0,
                    element_forces=_forces(1.0, 1.0), arm_command=ArmCommand.START_RELEASE)
    assert papers.mode == FingerMode.LOOSEN


def test_a_grasp_moved_up_raises_the_carry_with_it():
    up = (-0.02, 0.0, 0.0)
    for phase, waypoint in ((ArmPhase.MOVE3, ARM.p_AG_A), (ArmPhase.MOVE4, ARM.p_AG_B),
                            (ArmPhase.MOVE6, ARM.p_AG_B)):
        np.testing.assert_allclose(ARM.motion(phase, up)[0], np.add(waypoint, up))
        np.testing.assert_allclose(ARM.motion(phase, up, CarryRaise(raised=0.015))[0],
                                   np.add(waypoint, [-0.035, 0.0, 0.0]))
    np.testing.assert_allclose(ARM.motion(ArmPhase.SET_DOWN, up)[0],
                               np.add(ARM.p_AG_grasp, up))
    np.testing.assert_allclose(ARM.motion(ArmPhase.MOVE5, up)[0], ARM.p_AG_C)
    # Along the faces (a pivot's z_AG offset) the carry is not moved.
    np.testing.assert_allclose(ARM.motion(ArmPhase.MOVE4, (0.0, 0.0, 0.007))[0],
                               ARM.p_AG_B)


def test_the_default_carry_goes_carry_lift_above_table_1s():
    lifted = ArmTrajectoryConfig()
    assert lifted.carry_lift == pytest.approx(0.030)
    for phase, waypoint in ((ArmPhase.MOVE3, lifted.p_AG_A), (ArmPhase.MOVE4, lifted.p_AG_B),
                            (ArmPhase.MOVE6, lifted.p_AG_B)):
        np.testing.assert_allclose(lifted.motion(phase)[0], np.add(waypoint, [-0.03, 0, 0]))
        np.testing.assert_allclose(lifted.motion(phase, carry=CarryRaise(raised=0.015))[0],
                                   np.add(waypoint, [-0.045, 0.0, 0.0]))
    # The grasp, the set-down and the descent's end are where Table 1 has them.
    for phase, waypoint in ((ArmPhase.MOVE2, lifted.p_AG_grasp),
                            (ArmPhase.SET_DOWN, lifted.p_AG_grasp),
                            (ArmPhase.MOVE5, lifted.p_AG_C)):
        np.testing.assert_allclose(lifted.motion(phase)[0], waypoint)


# --- F2 with a margin for the reading ---------------------------------------------------

def test_the_predicted_limit_opens_at_F2_less_its_margin():
    config = dc.replace(CONFIG, force_limit="predicted", force_limit_margin=0.2)
    # 1.55 -> 1.62 N predicts 1.69 N a sample ahead: past 1.8 - 0.2 N, so it opens.
    state = _state(FingerMode.HOLD, last_sample=0.0, sample_forces=np.array([1.55, 1.0]))
    out = step(state, _inputs(element_forces=_forces(1.62, 1.0), sample=1.0,
                              stiffness_class=HARD, velocity_ratio=1.25), config, THETA,
               PHI)
    opened = (out.fingertip_x_FG - state.fingertip_x_FG) * [1, -1]
    assert opened[0] == pytest.approx(CONFIG.loosen_speed * CONFIG.period)
    at_F2 = step(state, _inputs(element_forces=_forces(1.62, 1.0), sample=1.0,
                                stiffness_class=HARD, velocity_ratio=1.25),
                 dc.replace(config, force_limit_margin=0.0), THETA, PHI)
    assert ((at_F2.fingertip_x_FG - state.fingertip_x_FG) * [1, -1])[0] <= 0.0


def test_the_paper_preset_is_every_rule_beyond_the_papers_off():
    paper = FingerControllerConfig(**PAPER_RULES)
    assert (paper.grip, paper.too_heavy, paper.grip_lost, paper.carry_contact) == (
        "classified", "ignore", "ignore", "ignore")
    assert (DEFAULT.grip, DEFAULT.too_heavy, DEFAULT.grip_lost, DEFAULT.carry_contact) == (
        "adaptive", "set_down", "stop", "raise")
    assert (paper.turning, paper.release_fingers) == ("ignore", "either")
    assert (DEFAULT.turning, DEFAULT.release_fingers) == ("regrasp_higher", "both")


# --- the force guard: F2 after the grasp halts the arm ---------------------------------

GUARD_MEASURED = dc.replace(DEFAULT, force_limit="measured")  # the guard on the reading
GUARD_HALT = dc.replace(GUARD_MEASURED, force_guard="halt")  # halting in every mode


def test_the_guard_is_reached_at_the_limit():
    assert rules.guard_reached([1.6, 0.9], 1.6)
    assert not rules.guard_reached([1.59, 1.59], 1.6)


@pytest.mark.parametrize("mode", [FingerMode.HOLD, FingerMode.RELEASE_WATCH,
                                  FingerMode.PIVOT_HOLD, FingerMode.CARRY_RAISE,
                                  FingerMode.RELEASE_ENDED, FingerMode.REGRASP_OPENED])
def test_a_force_at_F2_less_the_margin_after_the_grasp_halts_fingers_and_arm(mode):
    # 1.62 N on finger 2 (F2 1.8 N - margin 0.3 N = 1.5 N), a hold re-push step under way.
    state = _state(mode, repush_remaining=1e-4, last_sample=0.0)
    out = step(state, _inputs(element_forces=_forces(0.9, 1.62), sample=0.0,
                              stiffness_class=HARD, velocity_ratio=1.25),
               GUARD_HALT, THETA, PHI)
    assert out.mode == FingerMode.FORCE_HALT and out.status == FingerStatus.EMERGENCY_STOP
    assert out.repush_remaining == 0.0
    np.testing.assert_array_equal(out.fingertip_x_FG, state.fingertip_x_FG)  # no closing
    # The arm halts where it is, in whatever phase it moves.
    p = np.array([0.2, 0.25, -0.15])
    for phase in (ArmPhase.MOVE3, ArmPhase.MOVE4, ArmPhase.MOVE5, ArmPhase.SET_DOWN,
                  ArmPhase.MOVE6, ArmPhase.SHIFT, ArmPhase.BACK_OFF):
        halted, p_new, _ = arm_step(phase, p, out.status, ARM)
        assert halted == ArmPhase.HALTED
        np.testing.assert_array_equal(p_new, p)


def test_below_the_guard_the_hold_goes_on():
    state = _state(FingerMode.HOLD, last_sample=0.0)
    # 1.45 and 1.48 N: below F2 1.8 N - margin 0.3 N.
    out = step(state, _inputs(element_forces=_forces(1.45, 1.48), sample=0.0,
                              stiffness_class=HARD, velocity_ratio=1.25),
               GUARD_MEASURED, THETA, PHI)
    assert out.mode == FingerMode.HOLD


@pytest.mark.parametrize("mode", [FingerMode.GRASP, FingerMode.CLASSIFY,
                                  FingerMode.REPUSH, FingerMode.LOOSEN])
def test_the_guard_leaves_the_grasp_and_the_opening_to_their_own_rules(mode):
    state = _state(mode, last_sample=0.0, loosen_remaining=1e-3)
    out = step(state, _inputs(element_forces=_forces(1.65, 1.65), sample=0.0,
                              stiffness_class=HARD, velocity_ratio=1.25),
               GUARD_MEASURED, THETA, PHI)
    assert out.mode != FingerMode.FORCE_HALT


def test_predicted_the_guard_acts_on_a_still_sample_rising_toward_F2():
    # Still fingers, the force rising 0.15 N a sample (an outside load: a table the held
    # object is pressed on): 1.4 N now, 1.55 N predicted a sample ahead (the guard 1.5 N).
    state = _state(FingerMode.HOLD, last_sample=0.0, sample_forces=np.array([1.25, 1.2]))
    inputs = dict(element_forces=_forces(1.4, 1.3), sample=1.0, stiffness_class=HARD,
                  velocity_ratio=1.25)
    out = step(state, _inputs(**inputs), DEFAULT, THETA, PHI)
    assert out.mode == FingerMode.FORCE_HALT
    # The fingers moved over that sample: the rise is their own push, read as measured.
    moved = step(dc.replace(state, moved=True), _inputs(**inputs), DEFAULT, THETA, PHI)
    assert moved.mode != FingerMode.FORCE_HALT


def test_halted_a_finger_whose_force_still_rises_opens_slightly():
    state = _state(FingerMode.FORCE_HALT, last_sample=0.0,
                   sample_forces=np.array([1.5, 1.5]))
    out = step(state, _inputs(element_forces=_forces(1.7, 1.5), sample=1.0),
               DEFAULT, THETA, PHI)
    assert out.mode == FingerMode.FORCE_HALT
    step_m = DEFAULT.loosen_speed * DEFAULT.period
    np.testing.assert_allclose(out.fingertip_x_FG, state.fingertip_x_FG + [step_m, 0.0])
    # Between samples it goes on opening; a force that stopped rising holds.
    again = step(out, _inputs(element_forces=_forces(1.7, 1.5), sample=1.0),
                 DEFAULT, THETA, PHI)
    np.testing.assert_allclose(again.fingertip_x_FG, out.fingertip_x_FG + [step_m, 0.0])
    still = step(again, _inputs(element_forces=_forces(1.7, 1.5), sample=2.0),
                 DEFAULT, THETA, PHI)
    np.testing.assert_array_equal(still.fingertip_x_FG, again.fingertip_x_FG)


@pytest.mark.parametrize("mode, opened", [
    (FingerMode.RELEASE_WATCH, FingerMode.LOOSEN),
    (FingerMode.PIVOT_HOLD, FingerMode.REGRASP_OPEN),
    (FingerMode.TOO_HEAVY, FingerMode.LET_GO)])
def test_let_go_lowering_onto_a_support_the_guard_opens_the_fingers(mode, opened):
    # The descent (settled) or a set-down presses the object into the grip at 1.62 N.
    state = _state(mode, last_sample=0.0, watch_samples=DEFAULT.release_settle_samples)
    out = step(state, _inputs(element_forces=_forces(0.9, 1.62), sample=0.0,
                              stiffness_class=HARD, velocity_ratio=1.25),
               GUARD_MEASURED, THETA, PHI)
    assert out.mode == opened
    step_m = DEFAULT.loosen_speed * DEFAULT.period
    np.testing.assert_allclose(out.fingertip_x_FG, state.fingertip_x_FG + [step_m, -step_m])


@pytest.mark.parametrize("mode, watch_samples", [
    (FingerMode.HOLD, 0), (FingerMode.CARRY_RAISE, 0),
    (FingerMode.RELEASE_WATCH, DEFAULT.release_settle_samples - 1)])
def test_let_go_elsewhere_the_guard_halts(mode, watch_samples):
    # Carrying, or at the stop at B before the watch settles: the object is in the air.
    state = _state(mode, last_sample=0.0, watch_samples=watch_samples)
    out = step(state, _inputs(element_forces=_forces(0.9, 1.62), sample=0.0,
                              stiffness_class=HARD, velocity_ratio=1.25),
               GUARD_MEASURED, THETA, PHI)
    assert out.mode == FingerMode.FORCE_HALT


def test_the_papers_rules_have_no_guard():
    paper = FingerControllerConfig(**PAPER_RULES)
    assert paper.force_guard == "ignore" and DEFAULT.force_guard == "let_go"
    state = _state(FingerMode.HOLD, last_sample=0.0)
    out = step(state, _inputs(element_forces=_forces(1.7, 1.7), sample=0.0,
                              stiffness_class=HARD, velocity_ratio=1.25),
               paper, THETA, PHI)
    assert out.mode == FingerMode.HOLD


# --- centring: a grasp off the object's middle ------------------------------------------

def _off_pinch_forces(z_AG_sign1, z_AG_sign2, F=0.85, axis=2):
    """Element forces (2, N, 3): each finger's force F on the element of its first ring
    lying farthest along the AG axis (z_AG: the contact on a flank off the pinch; x_AG:
    below the dome's centre, on an object's top edge) x sign, with the contacts' offsets
    along it (2,) m."""
    forces, offsets = np.zeros((2, N, 3)), np.zeros(2)
    p_S = element_positions_S(THETA, PHI)
    for k, (finger, sign) in enumerate(zip(geo.FINGER_NAMES, (z_AG_sign1, z_AG_sign2))):
        R_AG_S = frames.R_AG_S(R_AG_FG_PINCH_Y, geo.FINGER_MOUNT_ANGLES[finger], GRASP_Q[k])
        z = (p_S @ R_AG_S.T)[:, axis] * sign
        i = int(np.argmax(np.where(THETA == 0.35, z, -np.inf)))
        forces[k, i, 2] = F
        offsets[k] = z[i] * sign
    return forces, offsets


def test_the_contact_offset_is_the_force_weighted_contact_point_along_z_AG():
    forces, offsets = _off_pinch_forces(1, -1)
    assert offsets[0] > 0.002 and offsets[1] < -0.002
    np.testing.assert_allclose(contact_offsets_AG(forces, element_positions_S(THETA, PHI),
                                                  GRASP_Q, R_AG_FG_PINCH_Y)[:, 2], offsets)
    # On the poles (a flat face across the middle): on the pinch, level with the centres
    # (x_AG, z_AG), a dome radius toward the other finger (y_AG).
    poles = contact_offsets_AG(_forces(0.8, 0.8), element_positions_S(THETA, PHI),
                               GRASP_Q, R_AG_FG_PINCH_Y)
    np.testing.assert_allclose(poles[:, [0, 2]], 0.0, atol=1e-12)
    np.testing.assert_allclose(np.abs(poles[:, 1]), geo.DOME_RADIUS)
    assert rules.off_the_pinch([0.003, 0.0025], 0.002)
    assert not rules.off_the_pinch([0.003, -0.003], 0.002)  # a turned face: both sides
    assert not rules.off_the_pinch([0.003, 0.001], 0.002)
    assert not rules.off_the_pinch([0.003, np.nan], 0.002)
    assert rules.below_the_domes([0.0034, 0.0031], 0.003)
    assert not rules.below_the_domes([0.0034, 0.0029], 0.003)
    assert not rules.below_the_domes([0.0034, np.nan], 0.003)


def test_a_grasp_ending_off_the_middle_opens_and_moves_toward_its_contacts():
    forces, offsets = _off_pinch_forces(-1, -1)
    state = _state(FingerMode.REPUSH, last_sample=0.0, sample_forces=np.array([0.8, 0.8]))
    out = _pinch(state, element_forces=forces, sample=1.0, stiffness_class=HARD,
                 velocity_ratio=1.25)
    assert out.mode == FingerMode.PIVOT_HOLD and out.status == FingerStatus.PIVOTING
    assert out.pending_shift == pytest.approx(ADAPTIVE.centring_gain * offsets.mean())
    # The arm, still at the grasping point, goes straight to the opening.
    phase, p, _ = arm_step(ArmPhase.WAIT_GRASP, np.array(ARM.p_AG_grasp), out.status, ARM)
    assert phase == ArmPhase.REGRASP_OPEN and PHASE_COMMAND[phase] == ArmCommand.REGRASP
    np.testing.assert_array_equal(p, ARM.p_AG_grasp)
    out = _pinch(out, sample=1.0, element_forces=forces, arm_command=ArmCommand.REGRASP)
    assert out.mode == FingerMode.REGRASP_OPEN


@pytest.mark.parametrize("change", [
    dict(signs=(1, -1)),                             # a turned face: across the middle
    dict(config=dict(centring="ignore")),            # the papers'
    dict(state=dict(regrasps=DEFAULT.max_regrasps))])  # no re-grasps left
def test_centring_needs_its_rule_both_contacts_on_one_side_and_a_regrasp_left(change):
    forces, _ = _off_pinch_forces(*change.get("signs", (1, 1)))
    config = dc.replace(ADAPTIVE, **change.get("config", {}))
    state = _state(FingerMode.REPUSH, last_sample=0.0, sample_forces=np.array([0.8, 0.8]),
                   **change.get("state", {}))
    out = _pinch(state, config, element_forces=forces, sample=1.0, stiffness_class=HARD,
                 velocity_ratio=1.25)
    assert out.mode == FingerMode.HOLD


RAISED = dict(grasp_offset_x_AG=-TURNING.turning_shift, regrasps=1)


def test_a_raised_grasp_on_the_objects_top_edges_goes_back_down():
    # Both contacts 3.4 mm below the domes' centres: the raise went above a short object
    # (0.5 mm would do: the patch cut off by the top edge above it).
    forces, offsets = _off_pinch_forces(1, 1, axis=0)
    assert np.all(offsets > TURNING.turning_top_offset)
    state = _state(FingerMode.REPUSH, last_sample=0.0, sample_forces=np.array([0.85, 0.85]),
                   **RAISED)
    out = _pinch(state, TURNING, element_forces=forces, sample=1.0, stiffness_class=HARD,
                 velocity_ratio=1.25)
    assert out.mode == FingerMode.PIVOT_HOLD and out.status == FingerStatus.PIVOTING
    assert out.pending_rise == TURNING.turning_shift and out.turning_undone


@pytest.mark.parametrize("change", [
    dict(signs=(-1, -1)),                           # above the centres: not the top edge
    dict(signs=(1, -1)),                            # one contact only
    dict(state=dict(grasp_offset_x_AG=0.0)),        # not raised
    dict(state=dict(turning_undone=True)),          # undone once already
    dict(state=dict(regrasps=DEFAULT.max_regrasps))])  # no re-grasp left
def test_going_back_down_needs_a_raised_grasp_on_two_top_edges(change):
    forces, _ = _off_pinch_forces(*change.get("signs", (1, 1)), axis=0)
    state = _state(FingerMode.REPUSH, last_sample=0.0, sample_forces=np.array([0.85, 0.85]),
                   **{**RAISED, **change.get("state", {})})
    out = _pinch(state, dc.replace(TURNING, **change.get("config", {})),
                 element_forces=forces, sample=1.0, stiffness_class=HARD,
                 velocity_ratio=1.25)
    assert out.mode == FingerMode.HOLD


def test_a_raised_grasp_closed_to_its_limit_short_of_the_grasp_force_goes_back_down():
    # On the top edges of a 32 mm box 8 mm below the domes' centres: the edges slip away
    # below them, the fingers close to their limit at 0.2 N, short of the grasp force.
    gap = DEFAULT.min_fingertip_separation / 2
    state = _state(FingerMode.REPUSH, x=(gap, -gap), last_sample=0.0, **RAISED)
    out = _pinch(state, TURNING, element_forces=_forces(0.2, 0.15), sample=1.0,
                 stiffness_class=HARD, velocity_ratio=1.25)
    assert out.mode == FingerMode.PIVOT_HOLD and out.pending_rise == TURNING.turning_shift
    # Not raised: the grasp closes on (the papers' way: it waits for the force).
    level = dc.replace(state, grasp_offset_x_AG=0.0)
    out = _pinch(level, TURNING, element_forces=_forces(0.2, 0.15), sample=1.0,
                 stiffness_class=HARD, velocity_ratio=1.25)
    assert out.mode == FingerMode.REPUSH


# --- too heavy: slid out of a grip at its cap before leaving the floor -------------------

@pytest.mark.parametrize("peak, x_AG_at_grasp, mode", [
    (1.45, 0.221, FingerMode.GAVE_UP),    # at the cap, risen 1 mm: leaving its floor
    (1.45, 0.2495, FingerMode.GAVE_UP),   # risen 29.5 mm, within too_heavy_max_rise
    (1.0, 0.221, FingerMode.GRIP_LOST),   # the grip was not at its limit
    (1.45, 0.2505, FingerMode.GRIP_LOST)])  # risen 30.5 mm: lifted, then lost
def test_a_grip_vanishing_at_the_cap_as_the_lift_starts_is_too_heavy(peak, x_AG_at_grasp,
                                                                    mode):
    state = _state(FingerMode.HOLD, last_sample=0.0, peak_force=peak,
                   x_AG_at_grasp=x_AG_at_grasp)
    out = _pinch(state, element_forces=_forces(0.01, 0.02), sample=1.0,
                 stiffness_class=HARD, velocity_ratio=1.25)
    assert out.mode == mode
    # Left standing where it slid out: the arm halts, no set-down onto it.
    if mode == FingerMode.GAVE_UP:
        assert out.status == FingerStatus.GAVE_UP
        phase, _, _ = arm_step(ArmPhase.MOVE3, np.array(ARM.p_AG_grasp), out.status, ARM)
        assert phase == ArmPhase.HALTED


def test_the_peak_force_is_the_grasps_largest_sample():
    state = _state(FingerMode.HOLD, last_sample=0.0, peak_force=1.2)
    out = _pinch(state, element_forces=_forces(1.3, 0.9), sample=1.0,
                 stiffness_class=HARD, velocity_ratio=1.25)
    assert out.peak_force == pytest.approx(1.3)
    out = _pinch(out, element_forces=_forces(1.0, 0.9), sample=2.0,
                 stiffness_class=HARD, velocity_ratio=1.25)
    assert out.peak_force == pytest.approx(1.3)
    # A new grasp starts from nothing.
    start = _pinch(_state(FingerMode.STANDBY, peak_force=1.3), sample=3.0,
                   arm_command=ArmCommand.START_GRASP)
    assert start.peak_force == 0.0


@pytest.mark.parametrize("mode", [FingerMode.GRASP, FingerMode.REPUSH])
def test_a_grasp_closed_to_its_limit_on_nothing_is_a_lost_grip(mode):
    gap = DEFAULT.min_fingertip_separation / 2
    closed = _state(mode, x=(gap, -gap), last_sample=0.0)
    out = _pinch(closed, element_forces=_forces(0.01, 0.0), sample=1.0,
                 stiffness_class=HARD, velocity_ratio=1.25,
                 arm_command=ArmCommand.START_GRASP)
    assert out.mode == FingerMode.GRIP_LOST and out.status == FingerStatus.GRIP_LOST
    # Not closed yet, or a force felt, or the papers' rules: the grasp goes on.
    for state, forces, config in ((_state(mode, x=(gap + 1e-3, -gap), last_sample=0.0),
                                   _forces(0.01, 0.0), DEFAULT),
                                  (closed, _forces(0.3, 0.0), DEFAULT),
                                  (closed, _forces(0.01, 0.0),
                                   dc.replace(DEFAULT, grip_lost="ignore"))):
        out = _pinch(state, config, element_forces=forces, sample=1.0,
                     stiffness_class=HARD, velocity_ratio=1.25,
                     arm_command=ArmCommand.START_GRASP)
        assert out.mode != FingerMode.GRIP_LOST


# --- the release on the ground's push -------------------------------------------------

@pytest.mark.parametrize("load, config, released", [
    (-0.1, DEFAULT, True),     # 0.04 N carried, then pushed up 0.1 N: the ground has it
    (0.0, DEFAULT, False),     # fallen 0.04 N: under the 0.1 N of release_load_drop
    (-0.1, dc.replace(DEFAULT, release_load_drop=0.0), False)])  # the papers': slip only
def test_the_watch_releases_once_the_ground_pushes_the_object_up_into_the_grip(
        load, config, released):
    state = _state(FingerMode.RELEASE_WATCH, last_sample=0.0, watch_load=0.04,
                   watch_samples=DEFAULT.release_settle_samples)
    out = _pinch(state, config, element_forces=_hanging_forces(0.0, weight=load, F=0.6),
                 sample=1.0, arm_command=ArmCommand.START_RELEASE, stiffness_class=SOFT,
                 velocity_ratio=0.25)
    assert (out.mode == FingerMode.LOOSEN) is released


def test_the_watch_starts_from_the_weight_the_shear_carries():
    state = _state(FingerMode.HOLD, last_sample=0.0)
    out = _pinch(state, element_forces=_hanging_forces(0.0, weight=0.04, F=0.6),
                 sample=1.0, arm_command=ArmCommand.START_RELEASE, stiffness_class=SOFT,
                 velocity_ratio=0.25)
    assert out.mode == FingerMode.RELEASE_WATCH
    assert out.watch_load == pytest.approx(0.04)


# --- one finger in contact: it waits for the other ---------------------------------------

@pytest.mark.parametrize("forces", [(0.3, 0.0), (0.0, 0.3)])
def test_a_finger_alone_in_contact_waits_while_the_other_closes_at_v0(forces):
    config = dc.replace(ADAPTIVE, first_contact="wait")
    state = _state(FingerMode.REPUSH, last_sample=0.0)
    out = _pinch(state, config, element_forces=_forces(*forces), sample=1.0,
                 stiffness_class=HARD, velocity_ratio=1.25)
    closed = np.abs(state.fingertip_x_FG) - np.abs(out.fingertip_x_FG)
    touching = np.array(forces) >= config.contact_force
    assert out.mode == FingerMode.REPUSH
    np.testing.assert_allclose(closed[touching], 0.0)
    np.testing.assert_allclose(closed[~touching], config.grasp_speed * config.period)


@pytest.mark.parametrize("forces, config", [
    ((0.3, 0.3), dict(first_contact="wait")),   # both touch: both re-push
    ((0.3, 0.0), dict(first_contact="push"))])  # the papers': the first one pushes
def test_both_in_contact_or_the_papers_rule_both_re_push_at_v_p(forces, config):
    config = dc.replace(ADAPTIVE, **config)
    state = _state(FingerMode.REPUSH, last_sample=0.0)
    out = _pinch(state, config, element_forces=_forces(*forces), sample=1.0,
                 stiffness_class=HARD, velocity_ratio=1.25)
    closed = np.abs(state.fingertip_x_FG) - np.abs(out.fingertip_x_FG)
    np.testing.assert_allclose(closed, config.repush_speed * 1.25 * config.period)


def test_a_waiting_finger_pushes_once_the_other_closed_to_its_limit_short_of_the_object():
    config = dc.replace(ADAPTIVE, first_contact="wait")
    gap = config.min_fingertip_separation / 2
    state = _state(FingerMode.REPUSH, x=(0.03, -gap), last_sample=0.0)
    out = _pinch(state, config, element_forces=_forces(0.3, 0.0), sample=1.0,
                 stiffness_class=HARD, velocity_ratio=1.25)
    assert out.fingertip_x_FG[0] == pytest.approx(0.03 - config.repush_speed * 1.25
                                                  * config.period)
    assert out.fingertip_x_FG[1] == -gap


@pytest.mark.parametrize("set_down_open, mode", [("floor", FingerMode.REGRASP_OPEN),
                                                 ("arrived", FingerMode.PIVOT_HOLD)])
def test_a_pivots_set_down_opens_on_the_floor_or_once_the_arm_is_back(set_down_open, mode):
    # The floor felt: the grip force rose 0.3 N with the fingers still, 1 mm above the
    # grasp point (x_AG at the grasp 0.221, the hand at 0.22).
    config = dc.replace(ADAPTIVE, pivot="regrasp", set_down_open=set_down_open)
    state = _state(FingerMode.PIVOT_HOLD, last_sample=0.0, x_AG_at_grasp=0.221,
                   sample_forces=np.array([1.0, 1.0]),
                   watch_samples=config.set_down_settle_samples - 1)  # settled
    out = _pinch(state, config, element_forces=_forces(1.3, 1.3), sample=1.0,
                 stiffness_class=HARD, velocity_ratio=1.25)
    assert out.mode == mode
    back = _pinch(state, config, element_forces=_forces(1.0, 1.0), sample=1.0,
                  stiffness_class=HARD, velocity_ratio=1.25, arm_command=ArmCommand.REGRASP)
    assert back.mode == FingerMode.REGRASP_OPEN


@pytest.mark.parametrize("mode, opened", [(FingerMode.PIVOT_HOLD, FingerMode.REGRASP_OPEN),
                                          (FingerMode.TOO_HEAVY, FingerMode.LET_GO),
                                          (FingerMode.UNHOLDABLE, FingerMode.LET_GO)])
def test_a_set_down_feels_the_floor_only_once_the_arms_turn_has_settled(mode, opened):
    # The force steps 0.3 N on every sample with the fingers still: the jolt of the arm's
    # turn from lifting to lowering on the first two, the floor from the third on.
    config = dc.replace(ADAPTIVE, pivot="regrasp")
    assert config.set_down_settle_samples == 3
    state = _state(mode, last_sample=0.0, x_AG_at_grasp=0.221)
    for sample in (1.0, 2.0, 3.0):
        state = _pinch(dc.replace(state, sample_forces=np.array([1.0, 1.0])), config,
                       element_forces=_forces(1.3, 1.3), sample=sample,
                       stiffness_class=HARD, velocity_ratio=1.25)
        assert state.watch_samples == sample
        assert state.mode == (opened if sample == 3.0 else mode)
    # 1: the earlier rule, the floor felt on the set-down's first sample.
    first = _pinch(_state(mode, last_sample=0.0, x_AG_at_grasp=0.221,
                          sample_forces=np.array([1.0, 1.0])),
                   dc.replace(config, set_down_settle_samples=1),
                   element_forces=_forces(1.3, 1.3), sample=1.0, stiffness_class=HARD,
                   velocity_ratio=1.25)
    assert first.mode == opened


def test_a_raised_grasp_closed_on_nothing_goes_back_down_opened_wide():
    gap = DEFAULT.min_fingertip_separation / 2
    raised = _state(FingerMode.GRASP, x=(gap, -gap), last_sample=0.0,
                    grasp_offset_x_AG=-DEFAULT.turning_shift, regrasps=1)
    out = _pinch(raised, DEFAULT, element_forces=_forces(0.01, 0.0), sample=1.0,
                 arm_command=ArmCommand.START_GRASP)
    assert out.mode == FingerMode.PIVOT_HOLD and out.status == FingerStatus.PIVOTING
    assert out.pending_rise == DEFAULT.turning_shift and out.turning_undone
    # The arm's REGRASP: the fingers open back to their initial opening, not 4 mm.
    out = _pinch(out, DEFAULT, sample=1.0, arm_command=ArmCommand.REGRASP)
    assert out.mode == FingerMode.REGRASP_OPEN
    assert out.loosen_remaining == pytest.approx(
        DEFAULT.initial_fingertip_x_FG[0] - gap - DEFAULT.loosen_speed * DEFAULT.period)
    # Not raised: the grip is lost, as before.
    out = _pinch(dc.replace(raised, grasp_offset_x_AG=0.0), DEFAULT,
                 element_forces=_forces(0.01, 0.0), sample=1.0,
                 arm_command=ArmCommand.START_GRASP)
    assert out.mode == FingerMode.GRIP_LOST
