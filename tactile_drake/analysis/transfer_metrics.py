"""Metrics of a transfer run, computed from its logged signals alone (so `analyze` can
recompute them from signals.npz). Keys are documented in the README.

Truth (plant) and measurement (sensor) are kept apart: forces named `true_*` or `peak_*`
come from the plant's contact results, `measured_*` from the sensor's calibrated output.
"""

import numpy as np

from tactile_drake.arm import geometry as geo
from tactile_drake.analysis.signals import (CLEAR_OF_FLOOR_MM, DROPPED_SLIP_MM, LIFTED_MM,
                                            SENSORS, dome_force_peaks, element_signal,
                                            finger_joint_angles, first_time, read_at_update,
                                            relative_slip_mm, rising_edges, sample_at,
                                            truth)
from tactile_drake.control.arm_trajectory import ArmPhase
from tactile_drake.control.finger_controller import FingerMode, select_slip_AG
from tactile_drake.control.handshake import FingerStatus
from tactile_drake.control.stiffness import STIFFNESS_CLASSES
from tactile_drake.station.objects import (combined_friction, expected_stiffness,
                                           object_spec)

GRAVITY = 9.81
# Feasible: held with at most this share of F2 per finger at the pair's friction, and a
# surface this far below the highest carry the arm reaches (m).
FEASIBLE_FORCE_SHARE = 0.8
FEASIBLE_SURFACE_MARGIN = 0.005


def feasibility(scenario, spec):
    """Whether the trial can be done at all, from the scene alone (physics, not the
    controller): the weight within two fingers' FEASIBLE_FORCE_SHARE x F2 x mu at
    Drake's combined friction of the object and the fingertips (m g <= 1.6 mu F2), and
    the place surface under what the arm carries over: its highest carry (B raised by
    carry_lift and max_carry_raise) with the object hanging below the hand as it was
    grasped (the grasping point's height above the floor it stood on)."""
    mu = combined_friction(spec.friction, scenario.fingertip.friction)
    weight = GRAVITY * spec.mass_kg * scenario.scene.object_mass_scale
    F2 = scenario.finger_controller.max_force
    arm = scenario.arm_trajectory
    carry_height = arm.p_AG_grasp[0] - arm.p_AG_B[0] + arm.carry_lift + arm.max_carry_raise
    holdable = bool(weight <= 2 * FEASIBLE_FORCE_SHARE * mu * F2)
    reachable = bool(scenario.scene.place_surface_height_mm * 1e-3
                     <= carry_height - FEASIBLE_SURFACE_MARGIN)
    return {"feasible": holdable and reachable, "holdable": holdable,
            "surface_reachable": reachable, "combined_friction": mu,
            "weight_N": weight, "highest_carry_mm": carry_height * 1e3}


def safe_end_times(t, mode):
    """(too_heavy_time_s, unholdable_time_s) from the finger modes (t (N,) s, mode (N,)):
    the first TOO_HEAVY, or GAVE_UP (left standing where it slid out of the grip), unless
    the object was set down UNHOLDABLE (still turning with no re-grasp left: then
    unholdable's, too_heavy None). None where neither came."""
    unholdable = first_time(t, mode == FingerMode.UNHOLDABLE)
    if unholdable is not None:
        return None, unholdable
    return first_time(t, np.isin(mode, (FingerMode.TOO_HEAVY, FingerMode.GAVE_UP))), None


def slip_x_AG(signals, scenario, finger):
    """Seed 000 Figs. 9-10: per sensor sample, the x_AG component (mm) of the displacement
    of the finger's max-normal-force slipping element (0 when none slips)."""
    layout = scenario.sensor.make_layout()
    name = SENSORS[finger - 1]
    t, d = element_signal(signals, name, "displacements")
    _, F = element_signal(signals, name, "measured_forces")
    q = sample_at(signals["plant.arm_state.t"], signals["plant.arm_state"], t)
    R = sample_at(signals["arm_interface.R_AG_FG.t"], signals["arm_interface.R_AG_FG"], t)
    joints = finger_joint_angles(q, finger)
    mount = geo.FINGER_MOUNT_ANGLES[finger]
    threshold = scenario.finger_controller.slip_threshold_grasp
    x = np.array([select_slip_AG(d[i], F[i], layout.theta, layout.phi, joints[i], mount,
                                 R[i].reshape(3, 3), threshold)[0] for i in range(len(t))])
    return t, x * 1e3


def _first_sign(t, x, threshold, start, end=None):
    """Sign of the first x beyond +-threshold in [start, end]: slip toward +-x_AG by
    the rule the controller releases by (a component, not just a length, above dr_L),
    so a sideways squeeze of the patch with a stray sign counts for neither."""
    mask = (t >= start) & (np.abs(x) > threshold)
    if end is not None:
        mask &= t <= end
    idx = np.flatnonzero(mask)
    return int(np.sign(x[idx[0]])) if idx.size else 0


def _drop_height_mm(t, p_AG_O, dome, support, weight, grasp_ended):
    """The farthest the object fell free (mm): from a truth sample where neither dome nor
    anything else touches it to the next where something carries half its weight."""
    if grasp_ended is None:
        return 0.0
    free = ((dome[0] < 0.02) & (dome[1] < 0.02) & (support < 0.05 * weight)
            & (t > grasp_ended))
    drop = 0.0
    for i in np.flatnonzero(rising_edges(free)):
        landed = np.flatnonzero((t > t[i]) & (support > 0.5 * weight))
        j = landed[0] if landed.size else len(t) - 1
        drop = max(drop, float(p_AG_O[j, 0] - p_AG_O[i, 0]) * 1e3)  # down is +x_AG
    return drop


def compute(signals, scenario):
    t, true = truth(signals)
    p_AG_O = true.p_AG_O
    support = np.linalg.norm(true.f_W_object_support, axis=1)
    dome = [np.linalg.norm(getattr(true, f"f_W_dome{k}"), axis=1) for k in geo.FINGER_NAMES]
    spec = object_spec(scenario.scene)
    weight = GRAVITY * spec.mass_kg * scenario.scene.object_mass_scale

    tc = signals["finger_controller.status.t"]
    status = signals["finger_controller.status"][:, 0]
    mode = signals["finger_controller.mode"][:, 0]
    # The arm's phase on the finger controller's ticks: the two update at their own
    # periods (arm_trajectory.period, finger_controller.period).
    phase = sample_at(signals["arm_trajectory.phase.t"], signals["arm_trajectory.phase"][:, 0],
                      tc)
    # A re-grasp sets the object down and grasps it again: the transfer is the last
    # grasp's, from the grasp after the last time the fingers stood open beside it.
    reopened = np.flatnonzero(mode == FingerMode.REGRASP_OPENED)
    last_grasp_start = tc[reopened[-1]] if reopened.size else -np.inf
    regrasps = (int(signals["finger_controller.regrasps"][-1, 0])
                if "finger_controller.regrasps" in signals else 0)
    grasp_ended = first_time(tc, (status == FingerStatus.GRASPING_ENDED)
                             & (tc > last_grasp_start))
    release = first_time(tc, mode == FingerMode.LOOSEN)
    halted = phase == ArmPhase.HALTED
    # The carry met something and the arm stopped holding it: at once (carry_contact
    # stop), or once raised as high as it goes (raise).
    carry_contact = first_time(tc, (mode == FingerMode.CARRY_CONTACT)
                               | ((mode == FingerMode.CARRY_RAISE) & halted))
    carry_raises = int(np.count_nonzero(rising_edges(mode == FingerMode.CARRY_RAISE)))
    too_heavy, unholdable = safe_end_times(tc, mode)
    grip_lost = first_time(tc, mode == FingerMode.GRIP_LOST)
    descend = first_time(tc, phase == ArmPhase.MOVE5)
    # The papers' F2 stop while grasping, or the force guard's halt after it (both the
    # arm's EMERGENCY_STOP).
    force_halt = first_time(tc, mode == FingerMode.FORCE_HALT)
    emergency = first_time(tc, (mode == FingerMode.EMERGENCY_STOP)
                           | (mode == FingerMode.FORCE_HALT))

    rise_mm = (p_AG_O[0, 0] - p_AG_O[:, 0]) * 1e3  # up is -x_AG
    lifted = bool(rise_mm.max() > LIFTED_MM)
    # Off its floor: carried by the fingers alone and risen clear of it (a block sliding
    # on its floor as the lift takes the load left it and touched it again 0.1 s later,
    # 0.02 mm up, read as a ground contact before the descent).
    airborne = first_time(t, (support < 0.05 * weight) & (rise_mm > CLEAR_OF_FLOOR_MM)
                           & (t >= (grasp_ended if grasp_ended is not None else np.inf)))
    ground_contact = None
    if airborne is not None:
        # The first contact it is not carried clear of again before the descent (a
        # raised carry lifts it off what it met), from its first touch (a twentieth of
        # its weight: a heavy object's first millimetre of hydroelastic margin carries
        # a fifth only after some 0.2 s of the descent).
        touching = support > 0.05 * weight
        clear_again = ~touching & (t < (descend or np.inf))
        for i in np.flatnonzero(rising_edges((t > airborne) & (support > 0.2 * weight))):
            if not np.any(clear_again[i:]):
                untouched = np.flatnonzero(~touching[:i])
                ground_contact = float(t[untouched[-1] + 1 if untouched.size else i])
                break

    max_slip = None
    if grasp_ended is not None:
        end = release if release is not None else t[-1]
        max_slip = float(relative_slip_mm(signals, grasp_ended, end)[1].max())
    early_touch = (ground_contact is not None and descend is not None
                   and ground_contact < descend)
    dropped = bool(lifted and ((max_slip or 0.0) > DROPPED_SLIP_MM or early_touch))

    # Resting on the place surface at the end: carried by it, free of the fingers, still.
    floor_x_AG = p_AG_O[0, 0] + spec.base_depth
    table_top = floor_x_AG - scenario.scene.place_surface_height_mm * 1e-3
    last = t >= t[-1] - 1.0
    resting_height_ok = abs(p_AG_O[-1, 0] - (table_top - spec.base_depth)) < 3e-3
    still = np.ptp(p_AG_O[last], axis=0).max() < 0.5e-3
    free = max(d[last].max() for d in dome) < 0.05
    carried = abs(support[last].mean() - weight) < 0.2 * weight
    released_on_ground = bool(release is not None and resting_height_ok and still
                              and free and carried)

    drop_height_mm = _drop_height_mm(t, p_AG_O, dome, support, weight, grasp_ended)

    release_delay = (release - ground_contact
                     if release is not None and ground_contact is not None else None)
    peak_true, peak_contact = dome_force_peaks(true)
    F2 = scenario.finger_controller.max_force
    measured_totals, peak_element, at_stop = [], [], None
    for name in SENSORS:
        t_F, F = element_signal(signals, name, "measured_forces")
        measured_totals.append(float(F[:, :, 2].sum(axis=1).max()))
        peak_element.append(float(F[:, :, 2].max()))
        if emergency is not None:
            # Why it stopped: the reading it acted on.
            at_stop = (at_stop or []) + [float(read_at_update(t_F, F, emergency)[:, 2].sum())]
    cls = int(signals["stiffness_classifier.stiffness_class"][-1, 0])

    t1, x1 = slip_x_AG(signals, scenario, 1)
    # Samples whose whole 100 ms window lies in the lift (the one before shows the last
    # re-push squeezing the patch, not slip).
    lift = first_time(tc, (phase == ArmPhase.MOVE3) & (tc > last_grasp_start))
    lift_start = lift + scenario.sensor.period if lift is not None else np.inf
    dr_mm = scenario.finger_controller.slip_threshold_release * 1e3
    slip_sign_lifting = _first_sign(t1, x1, dr_mm, lift_start, descend)
    slip_sign_at_ground = (_first_sign(t1, x1, dr_mm, ground_contact)
                           if ground_contact is not None else 0)

    success = bool(lifted and not dropped and released_on_ground and emergency is None
                   and max(peak_true) <= F2
                   and release_delay is not None and 0.0 <= release_delay <= 1.0)
    return {
        "success": success,
        "lifted": lifted,
        "dropped": dropped,
        "released_on_ground": released_on_ground,
        "emergency_stop_time_s": emergency,
        "emergency_stop_measured_force_N": at_stop,
        "force_halt_time_s": force_halt,
        "carry_contact_time_s": carry_contact,
        "carry_raises": carry_raises,
        "too_heavy_time_s": too_heavy,
        "unholdable_time_s": unholdable,
        "let_go": bool(np.any(mode == FingerMode.GAVE_UP)),
        "grip_lost_time_s": grip_lost,
        "halted": bool(halted[-1]),
        "drop_height_mm": drop_height_mm,
        "feasibility": feasibility(scenario, spec),
        "stiffness_class": STIFFNESS_CLASSES[cls] if cls >= 0 else "unclassified",
        # The class that counts as correct ('' where either counts).
        "expected_stiffness_class": expected_stiffness(scenario.scene),
        "grasp_ended_time_s": grasp_ended,
        "regrasps": regrasps,
        "regrasp_times_s": [float(tc[i]) for i in np.flatnonzero(
            rising_edges(mode == FingerMode.PIVOT_HOLD))],
        "ground_contact_time_s": ground_contact,
        "release_time_s": release,
        "release_delay_s": release_delay,
        "peak_total_normal_force_N": peak_true,
        "peak_contact_force_N": peak_contact,
        "peak_measured_total_normal_force_N": measured_totals,
        "peak_element_normal_force_N": max(peak_element),
        "max_lift_mm": float(rise_mm.max()),
        "max_slip_while_held_mm": max_slip,
        "first_slip_sign_x_AG_while_lifting": slip_sign_lifting,
        "first_slip_sign_x_AG_at_ground_contact": slip_sign_at_ground,
        "object_final_position_mm": [float(v) for v in p_AG_O[-1] * 1e3],
        "object_weight_N": weight,
    }
