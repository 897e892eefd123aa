"""Metrics of the sudden-weight-change run (seed 001 §III B, Fig. 6), from its logged
signals and the scenario alone.

Each pour i opens a window [t_i, t_(i+1)) (the last one runs to the end). In it:
    slip detected   a sensor sample in which some element's centroid displacement
                    |d_j| = hypot(dx_j, dy_j) exceeds dr_G (finger_controller.
                    slip_threshold_grasp), either finger: what the controller watches;
    re-push event   the start of a closing run of the fingertip targets (the distance
                    between the two targets shrinks on a tick after a tick where it did
                    not) while the controller is in HOLD;
    grip closed     how much that distance shrank over the window (mm).
True slip is the plant's: the motion of the object's origin relative to the fingertips
(the midpoint of the dome centres) in AG, from when the grasp ended.

Creep is the same relative motion while the load and the grip stay put: per hold, from
CREEP_SETTLE_S after the cup is up at B (the arm's CARRY phase) or after a pour ends, to
the next pour or the end of the run, over the stretches where the fingertip targets have
not moved for CREEP_STILL_S, the speed of one least-squares slope through every stretch
(each its own offset; mm/s). A hold re-push step (the shear margin tops the grip up as
the load's share of it grows) moves the cup with the fingers; that is the grip acting,
not creep, so the stretches leave it out. A cup held well inside its friction cone does
not move; Drake's regularised friction lets it drift. The claim is stated over
CREEP_HORIZON_S, the run's 45 s of pours, at the heaviest load (the run holds that load
only 12 s, so its rate is scaled).
"""

import numpy as np

from tactile_drake.arm import geometry as geo
from tactile_drake.arm import frames
from tactile_drake.analysis.signals import (DROPPED_SLIP_MM, LIFTED_MM, SENSORS,
                                            dome_force_peaks, element_signal, finger_joint_angles,
                                            first_time, offset_from_fingertips,
                                            relative_slip_mm, rising_edges, sample_at,
                                            truth)
from tactile_drake.control.arm_trajectory import ArmPhase
from tactile_drake.control.finger_controller import FingerMode
from tactile_drake.control.handshake import FingerStatus
from tactile_drake.station.objects import object_spec
from tactile_drake.experiments.pours import mass_schedule

MAX_SLIP_WHILE_HELD_MM = 2.0  # what the issue holds the run to
# After a pour the cup slides 0.1-0.4 mm/s while the grip re-pushes, for 1.5-2 s (the
# default run), then drifts steadily: from 3 s on a hold's motion is creep.
CREEP_SETTLE_S = 3.0
CREEP_HORIZON_S = 45.0  # the weight change's pours, 40 to 85 s
# A hold re-push step (0.1-0.4 s) moves the cup 0.05-0.07 mm; it is still 0.2 s after.
CREEP_STILL_S = 0.5


def element_displacements_AG(signals, scenario, finger):
    """(t (T,) s, d_AG (T, N, 3) m): every element's centroid displacement per sample
    carried to AG (seed 000 eqs. 3-10) with the finger's pose at that sample."""
    layout = scenario.sensor.make_layout()
    name = SENSORS[finger - 1]
    t, d = element_signal(signals, name, "displacements")
    q = sample_at(signals["plant.arm_state.t"], signals["plant.arm_state"], t)
    R = sample_at(signals["arm_interface.R_AG_FG.t"], signals["arm_interface.R_AG_FG"], t)
    joints = finger_joint_angles(q, finger)
    mount = geo.FINGER_MOUNT_ANGLES[finger]
    return t, np.stack([frames.element_displacements_to_AG(
        d[i], layout.theta, layout.phi, joints[i], mount, R[i].reshape(3, 3))
        for i in range(len(t))])


def slip_samples(signals, threshold):
    """(t (T,) s, slipping (T,) bool): samples where some element of either finger has
    |d_j| > threshold (m)."""
    t = signals[f"{SENSORS[0]}.displacements.t"]
    slipping = np.zeros(len(t), dtype=bool)
    for name in SENSORS:
        _, d = element_signal(signals, name, "displacements")
        slipping |= np.hypot(d[..., 0], d[..., 1]).max(axis=1) > threshold
    return t, slipping


def repush_onsets(signals):
    """(t (T,) s, onset (T,) bool): ticks where the fingertip targets start closing in
    HOLD, and the targets' distance (T,) m."""
    t = signals["finger_controller.fingertip_targets.t"]
    x = signals["finger_controller.fingertip_targets"]
    gap = x[:, 0] - x[:, 1]
    closing = np.concatenate([[False], np.diff(gap) < 0.0])
    onset = rising_edges(closing)
    hold = signals["finger_controller.mode"][:, 0] == FingerMode.HOLD
    return t, onset & hold, gap


def last_onset_before(t, mask, before):
    """The start time of the last run of mask that starts before `before`, or None."""
    idx = np.flatnonzero(rising_edges(mask) & (t < before))
    return float(t[idx[-1]]) if idx.size else None


def hold_intervals(held_from, pours, pour_duration_s, end, settle_s=CREEP_SETTLE_S):
    """[(start, end)] s of the holds between load changes: from settle_s after held_from
    (None: not held before the first pour, that hold is left out) and after each pour's
    end, to the next pour or `end`. A hold may be empty (start >= end)."""
    starts = [held_from] + [time_s + pour_duration_s for time_s, _ in pours]
    ends = [time_s for time_s, _ in pours] + [end]
    return [None if a is None else (a + settle_s, b) for a, b in zip(starts, ends)]


def fingers_still(signals, t, still_s=CREEP_STILL_S):
    """(T,) bool at times t (s): the fingertip targets have not moved for still_s."""
    tc = signals["finger_controller.fingertip_targets.t"]
    x = signals["finger_controller.fingertip_targets"]
    moves = tc[1:][np.any(np.diff(x, axis=0) != 0.0, axis=1)]
    last = np.searchsorted(moves, t, side="right") - 1
    return (last < 0) | (t - moves[np.maximum(last, 0)] >= still_s)


def creep_rate_mm_per_s(t, r, still=None):
    """The speed (mm/s) of one least-squares slope of r (T, 3) m against t (T,) s through
    every run of `still` samples (T,) bool (default all), each run its own offset, each
    component fitted alone; None with fewer than 3 samples in runs of 3 or more."""
    still = np.ones(len(t), dtype=bool) if still is None else np.asarray(still, bool)
    run = np.cumsum(rising_edges(still))
    numerator, denominator, samples = np.zeros(np.shape(r)[1]), 0.0, 0
    for k in np.unique(run[still]):
        members = still & (run == k)
        if members.sum() < 3:
            continue
        dt = t[members] - t[members].mean()
        numerator += dt @ (r[members] - r[members].mean(axis=0))
        denominator += dt @ dt
        samples += int(members.sum())
    if samples < 3 or not denominator > 0:
        return None
    return float(np.linalg.norm(numerator / denominator) * 1e3)


def creep_over_horizon_mm(holds, horizon_s=CREEP_HORIZON_S):
    """The creep rate of the heaviest load's hold (the last of equal ones) x horizon_s
    (mm); None without holds or when that hold has no rate."""
    if not holds:
        return None
    heaviest = max(reversed(holds), key=lambda h: h["load_g"])
    rate = heaviest["creep_rate_mm_per_s"]
    return None if rate is None else rate * horizon_s


def hold_creep(signals, held_from, pours, pour_duration_s, end, base_mass_kg):
    """Per hold of hold_intervals, [start, end): its times, load (g), creep rate (mm/s)
    and the time the fingers were still in it (s)."""
    loads = [base_mass_kg] + [m for _, m in mass_schedule(base_mass_kg, pours)]
    holds = []
    for interval, load in zip(hold_intervals(held_from, pours, pour_duration_s, end), loads):
        if interval is None:
            continue
        start, stop = interval
        t, r = offset_from_fingertips(signals, start, stop)
        before = t < stop  # the sample at the next pour may carry its load
        still = fingers_still(signals, t) & before
        holds.append({"start_s": start, "end_s": stop, "load_g": load * 1e3,
                      "creep_rate_mm_per_s": creep_rate_mm_per_s(t, r, still),
                      "still_s": float(np.count_nonzero(still) * np.mean(np.diff(t)))
                      if len(t) > 1 else 0.0})
    return holds


def pour_metrics(signals, scenario, start, end, t_slip, slipping, t_c, onset, gap):
    """One pour's window [start, end)."""
    in_slip = (t_slip >= start) & (t_slip < end)
    in_control = (t_c >= start) & (t_c < end)
    closed = gap[in_control]
    totals = [element_signal(signals, name, "measured_forces")[1][:, :, 2].sum(axis=1)
              for name in SENSORS]
    before = [float(sample_at(t_slip, F, start)) for F in totals]
    after = [float(F[in_slip][-1]) for F in totals]
    _, slip = relative_slip_mm(signals, start, end)
    slip_time = first_time(t_slip[in_slip], slipping[in_slip])
    repush_time = first_time(t_c[in_control], onset[in_control])
    return {
        "slip_detected_time_s": slip_time,
        "slip_samples": int(slipping[in_slip].sum()),
        "first_repush_time_s": repush_time,
        "repush_events": int(onset[in_control].sum()),
        "grip_closed_mm": float((closed[0] - closed.min()) * 1e3),
        "measured_total_normal_force_before_N": before,
        "measured_total_normal_force_after_N": after,
        "true_slip_mm": float(slip.max()),
        "slip_detected": slip_time is not None,
        "grip_tightened": bool(repush_time is not None and closed.min() < closed[0]),
    }


def compute(signals, scenario):
    pours = scenario.weight_change.pours
    end = scenario.duration_s
    t, true = truth(signals)
    p_AG_O = true.p_AG_O
    rise_mm = (p_AG_O[0, 0] - p_AG_O[:, 0]) * 1e3  # up is -x_AG
    tc = signals["finger_controller.status.t"]
    status = signals["finger_controller.status"][:, 0]
    mode = signals["finger_controller.mode"][:, 0]
    grasp_ended = first_time(tc, status == FingerStatus.GRASPING_ENDED)
    emergency = first_time(tc, mode == FingerMode.EMERGENCY_STOP)

    t_slip, slipping = slip_samples(signals, scenario.finger_controller.slip_threshold_grasp)
    t_c, onset, gap = repush_onsets(signals)
    starts = [p[0] for p in pours]
    base = object_spec(scenario.scene).mass_kg * scenario.scene.object_mass_scale
    per_pour = [pour_metrics(signals, scenario, a, b, t_slip, slipping, t_c, onset, gap)
                for a, b in zip(starts, starts[1:] + [end])]

    max_slip = None
    if grasp_ended is not None:
        max_slip = float(relative_slip_mm(signals, grasp_ended, end)[1].max())
    lifted_at_first_pour = bool(sample_at(t, rise_mm, starts[0]) > LIFTED_MM)
    phase_t = signals["arm_trajectory.phase.t"]
    held_from = last_onset_before(phase_t, signals["arm_trajectory.phase"][:, 0]
                                  == ArmPhase.CARRY, starts[0])
    holds = hold_creep(signals, held_from, pours, scenario.weight_change.pour_duration_s,
                       end, base)
    dropped = bool(max_slip is None or max_slip > DROPPED_SLIP_MM
                   or (lifted_at_first_pour and rise_mm[-1] < LIFTED_MM))
    peak_true, peak_contact = dome_force_peaks(true)
    peak_measured = [float(element_signal(signals, name, "measured_forces")[1][:, :, 2]
                           .sum(axis=1).max()) for name in SENSORS]
    F2 = scenario.finger_controller.max_force
    success = bool(lifted_at_first_pour and not dropped and emergency is None
                   and all(p["slip_detected"] and p["grip_tightened"] for p in per_pour)
                   and max_slip <= MAX_SLIP_WHILE_HELD_MM and max(peak_true) <= F2)
    return {
        "success": success,
        "dropped": dropped,
        "lifted_before_first_pour": lifted_at_first_pour,
        "grasp_ended_time_s": grasp_ended,
        "emergency_stop_time_s": emergency,
        "pours": [{"time_s": a, "volume_ml": v, "mass_after_kg": m, **p}
                  for (a, v), (_, m), p in zip(pours, mass_schedule(base, pours), per_pour)],
        "slip_detected_after_every_pour": all(p["slip_detected"] for p in per_pour),
        "grip_tightened_after_every_pour": all(p["grip_tightened"] for p in per_pour),
        "max_slip_while_held_mm": max_slip,
        "holds": holds,
        "creep_over_45_s_at_heaviest_load_mm": creep_over_horizon_mm(holds),
        "peak_total_normal_force_N": peak_true,
        "peak_contact_force_N": peak_contact,
        "peak_measured_total_normal_force_N": peak_measured,
        "max_force_F2_N": F2,
        "object_empty_mass_kg": base,
    }
