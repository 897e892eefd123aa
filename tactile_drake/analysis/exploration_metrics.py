"""Metrics of an exploration run, computed from its logged signals alone (so `analyze` can
recompute them from signals.npz).

Finger positions are measured: the forward kinematics (the arm's own model) of the
logged joint angles `plant.arm_state` (ideal encoders), every 100 ms. From them:
    s       position along the object of the FG origin: start_position + the distance FG
            moved along SLIDE_DIRECTION_AG from p_AG_FG_start (m)
    x_k     dome-centre x_FG of finger k (m)
    width   the reconstructed width x1 - x2 - 2R (reconstruct_contour: the dome poles
            assumed to face the object)
Forces: `measured` is each finger's F_k, the sum of its elements' measured F_z (what
the controller regulates); `true` the same sum of the elements' true normal loads.
The window is the slide: from SETTLE_DISTANCE after the arm started sliding to the end
of the slide.

Keys (lengths mm, forces N): contour_rms_error_mm, contour_max_error_mm,
contour_mean_error_mm (the bias), explored_length_mm (span of s in the window),
surface_rms_error_mm [finger 1, 2] (each finger's surface against the true side of the
object, so an offset of the object from FG shows), share_in_band_measured,
share_in_band_true [finger 1, 2] (fraction of 100 ms samples with F1 < F <= F2),
mean_true_normal_force_N, peak_true_normal_force_N [finger 1, 2], touch_time_s,
position_source; and, for keeping touch through the concave parts:
    share_in_contact_measured, share_in_contact_true [finger 1, 2]: fraction of the
        window's 100 ms samples in contact: some element's measured F_z above
        CONTACT_FORCE_N (the sensor reports exactly 0 off contact), resp. the sum of
        the elements' true normal loads above it;
    stop_engaged_time_s, stop_engaged_t_s, stop_engaged_s_mm: how long and where (lists
        of [start, end] in time and in s; empty when never) the fingers' minimum-width
        stop held them back: a 25 ms controller tick with some finger's flag CLOSE and
        the targets' dome-surface gap at controller.min_width (stop_engaged);
    segments: per part of the profile in the window (profile_segments: 'narrowing'
        from a convex to a concave peak, 'widening' after it) its s_mm range and per
        finger its representative_element (the element most often reading the largest
        measured F_z over its contact samples), representative_share (how often),
        ring1_representative_element (the same among the first ring around the pole,
        which shows the contact moving while the pole element stays largest), and
        contact_side_deg (the median contact_side_angle_deg over its contact samples);
    concave_peaks: per concave peak with a segment on each side, its s_mm, per finger
        representative_element_before_after, ring1_representative_element_before_after,
        contact_side_deg_before_after, and the
        force before / at / after it (concave_peak_windows): element_force_mean_N,
        element_force_max_N (each sample's largest element F_z) and total_force_mean_N
        (F_k), each a dict before/at/after of [finger 1, 2];
    representative_element_changes_at_concave,
    ring1_representative_element_changes_at_concave, contact_side_flips_at_concave,
    concave_peak_force_higher_than_before: per concave peak [finger 1, 2]: the
        (first ring's) representative element differs on the two sides; the contact
        side angle changes
        sign; the largest element's force at the peak exceeds that before it in mean and
        in max.
"""

import numpy as np
from pydrake.multibody.plant import MultibodyPlant

from tactile_drake.arm import geometry as geo
from tactile_drake.analysis.signals import SENSORS, element_signal, sample_at
from tactile_drake.control.exploration import ExplorationFlag, surface_gap
from tactile_drake.control.exploration_arm import SLIDE_DIRECTION_AG
from tactile_drake.station.model_package import make_parser

SETTLE_DISTANCE = 0.001  # m slid before the window opens
# An element's F_z above this is contact: F1 / 16, far below the regulated band, far
# above the float noise of a sensor that reports exactly 0 off contact.
CONTACT_FORCE_N = 0.005
STOP_TOLERANCE = 1e-9  # m: targets this close to min_width sit at the stop


def reconstruct_contour(fingertip_x1, fingertip_x2, dome_radius):
    """Object surface seen by each finger, as distances from the FG origin (m).

    fingertip_x1, fingertip_x2: (n,) dome-centre x_FG of fingers 1, 2 (m).
    Returns (2, n): x1 - R and -x2 - R, each finger's dome centre minus the dome radius
    (the pole assumed to face the object); their sum is the estimated object width.
    On a slope of angle alpha the dome touches off its pole, which biases that estimate
    outward by about R alpha^2 / 2 (0.40 mm for R = 10 mm on the 16 deg steepest part
    of the default SinusoidProfile), and the dome's penetration F_k / k biases it inward.
    """
    return np.stack([np.asarray(fingertip_x1, float) - dome_radius,
                     -np.asarray(fingertip_x2, float) - dome_radius])


def contour_errors(s_positions, estimated_width, profile, mask):
    """Width error against profile.width(s) over the samples where mask is true.

    s_positions: (n,) position along the object (m); estimated_width: (n,) m;
    profile: SinusoidProfile; mask: (n,) bool. Returns dict of rms_mm and max_mm (the
    rms and largest absolute error, mm) and explored_length_mm (span of s, mm).
    """
    mask = np.asarray(mask, dtype=bool)
    if not mask.any():
        raise ValueError("contour_errors: mask selects no samples")
    s = np.asarray(s_positions, dtype=float)[mask]
    error = np.asarray(estimated_width, dtype=float)[mask] - profile.width(s)
    return dict(rms_mm=1e3 * float(np.sqrt(np.mean(error ** 2))),
                max_mm=1e3 * float(np.abs(error).max()),
                explored_length_mm=1e3 * float(s.max() - s.min()))


def share_in_band(normal_forces, lower_force, upper_force):
    """Fraction of normal forces F (N) in the HOLD band lower_force < F <= upper_force."""
    forces = np.asarray(normal_forces, dtype=float)
    if forces.size == 0:
        raise ValueError("share_in_band: no forces given")
    return float(np.mean((forces > lower_force) & (forces <= upper_force)))


def forward_kinematics(q):
    """p_AG_FG (n, 3) m and the dome-centre x_FG of fingers 1, 2 (n, 2) m, from joint
    angles q (n, 11) in arm_geometry.ALL_JOINTS order, by the arm model's kinematics."""
    plant = MultibodyPlant(0.0)
    arm = make_parser(plant).AddModels(url="package://tactile_drake/arm.sdf")[0]
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("torso", arm))
    plant.Finalize()
    context = plant.CreateDefaultContext()
    AG, FG = plant.GetFrameByName("AG"), plant.GetFrameByName("FG")
    S = [plant.GetFrameByName(name) for name in SENSORS]
    p_AG_FG, x_FG = np.zeros((len(q), 3)), np.zeros((len(q), 2))
    for i, q_i in enumerate(q):
        plant.SetPositions(context, arm, q_i)
        p_AG_FG[i] = plant.CalcRelativeTransform(context, AG, FG).translation()
        x_FG[i] = [plant.CalcRelativeTransform(context, FG, S_k).translation()[0]
                   for S_k in S]
    return p_AG_FG, x_FG


def finger_signals(signals, scenario):
    """The measured geometry and forces per 100 ms sample: dict of t (n,), s (n,),
    x_FG (n, 2), p_AG_FG (n, 3), width (n,), surfaces (2, n), element_forces_measured
    (2, n, N) (each element's measured F_z), forces_measured and forces_true (2, n)
    (F_k, the sum of the elements' F_z as the controller takes it, resp. of their true
    normal loads), slide_distance (n,), all SI."""
    config = scenario.exploration
    t = signals["plant.arm_state.t"]
    p_AG_FG, x_FG = forward_kinematics(signals["plant.arm_state"][:, :len(geo.ALL_JOINTS)])
    s = config.start_position + (p_AG_FG - config.p_AG_FG_start) @ np.asarray(
        SLIDE_DIRECTION_AG)
    surfaces = reconstruct_contour(x_FG[:, 0], x_FG[:, 1], config.controller.dome_radius)
    F_z = {}
    for port in ("measured_forces", "true_loads"):
        F_z[port] = np.array([sample_at(*element_signal(signals, name, port), t)[:, :, 2]
                              for name in SENSORS])
    slide = sample_at(signals["exploration_arm.slide_distance.t"],
                      signals["exploration_arm.slide_distance"][:, 0], t)
    return dict(t=t, s=s, x_FG=x_FG, p_AG_FG=p_AG_FG, width=surfaces.sum(axis=0),
                surfaces=surfaces, element_forces_measured=F_z["measured_forces"],
                forces_measured=F_z["measured_forces"].sum(axis=2),
                forces_true=F_z["true_loads"].sum(axis=2), slide_distance=slide)


def exploring_mask(finger, scenario):
    """The samples of the slide window (see the module docstring)."""
    slide = finger["slide_distance"]
    return (slide > SETTLE_DISTANCE) & (slide < scenario.exploration.explored_length)


def true_centre_x_FG(finger, scenario):
    """x_FG (n,) of the object's centre line: the object lies along SLIDE_DIRECTION_AG
    through p_AG_FG_start, and x_FG = y_AG in the grasp posture."""
    return scenario.exploration.p_AG_FG_start[1] - finger["p_AG_FG"][:, 1]


def in_contact(element_forces, threshold=CONTACT_FORCE_N):
    """(...) bool: some element's F_z above threshold (N), from element_forces (..., N)."""
    return np.asarray(element_forces, dtype=float).max(axis=-1) > threshold


def stop_engaged(fingertip_targets, flags, dome_radius, min_width):
    """(n,) bool: the minimum-width stop holds the fingers back on each controller tick:
    some finger's flag is CLOSE and the targets' dome-surface gap is at min_width.
    fingertip_targets (n, 2) dome-centre x_FG targets (m); flags (n, 2) ExplorationFlag."""
    x = np.asarray(fingertip_targets, dtype=float)
    at_stop = surface_gap(x[:, 0], x[:, 1], dome_radius) - min_width <= STOP_TOLERANCE
    return at_stop & (np.asarray(flags) == ExplorationFlag.CLOSE).any(axis=1)


def intervals(values, mask):
    """[[first, last]] values at each run of consecutive True in mask (n,)."""
    edges = np.diff(np.concatenate([[0], np.asarray(mask, dtype=int), [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
    return [[float(values[a]), float(values[b])] for a, b in zip(starts, ends)]


def profile_segments(profile, s_min, s_max):
    """[(kind, s_start, s_end)] (m): [s_min, s_max] cut at the profile's width extremes,
    kind 'narrowing' (towards a concave peak, at an odd multiple of period / 2) or
    'widening' (away from one)."""
    half = profile.period / 2
    first = np.floor(s_min / half)
    k = np.arange(first, max(np.ceil(s_max / half), first + 1))
    cuts = np.clip(np.append(k, k[-1] + 1) * half, s_min, s_max)
    return [("narrowing" if int(k_i) % 2 == 0 else "widening", float(a), float(b))
            for k_i, a, b in zip(k, cuts[:-1], cuts[1:]) if b > a]


def representative_element(element_forces, candidates=None, threshold=CONTACT_FORCE_N):
    """(element, share): among the elements `candidates` (indices; all when None), the
    one most often reading the largest F_z over the contact samples of element_forces
    (n, N), and the share of them it does; (None, 0.0) without contact."""
    F = np.asarray(element_forces, dtype=float)
    index = np.arange(F.shape[1]) if candidates is None else np.asarray(candidates)
    top = index[F[in_contact(F, threshold)][:, index].argmax(axis=1)]
    if not top.size:
        return None, 0.0
    counts = np.bincount(top)
    return int(counts.argmax()), float(counts.max() / top.size)


def contact_side_angle_deg(element_forces, theta, phi):
    """(n,) the contact's side along the sensor's x_S axis (deg): the arcsine of the
    force-weighted mean x_S component of the elements' normals, sin(theta) cos(phi);
    NaN without force. element_forces (n, N) F_z; theta, phi (N,) element angles (rad).
    In the grasp posture x_S lies along the slide (+z_AG for finger 1, -z_AG for 2)."""
    F = np.asarray(element_forces, dtype=float)
    total = F.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = F @ (np.sin(theta) * np.cos(phi)) / total
    return np.degrees(np.arcsin(np.clip(np.where(total > 0, ratio, np.nan), -1, 1)))


def concave_peak_windows(s, s_peak, period):
    """{before, at, after}: (n,) bool masks of s (m) within [s_peak - 3P/8, s_peak - P/8),
    [s_peak - P/8, s_peak + P/8], (s_peak + P/8, s_peak + 3P/8] (P = period)."""
    d = np.asarray(s, dtype=float) - s_peak
    eighth = period / 8
    return {"before": (d >= -3 * eighth) & (d < -eighth), "at": np.abs(d) <= eighth,
            "after": (d > eighth) & (d <= 3 * eighth)}


def concave_metrics(s, element_forces, total_forces, layout, profile):
    """The segments, concave_peaks and per-peak summaries of the module docstring.
    s (n,) m; element_forces (2, n, N) measured F_z; total_forces (2, n) F_k;
    layout: the sensor's DomeLayout; profile: SinusoidProfile."""
    contact = in_contact(element_forces)
    sides = np.array([contact_side_angle_deg(F, layout.theta, layout.phi)
                      for F in element_forces])
    first_ring = np.flatnonzero(layout.ring_index == 1)  # the ring around the pole
    parts = profile_segments(profile, float(s.min()), float(s.max()))
    segments = []
    for kind, a, b in parts:
        w = (s >= a) & (s <= b)
        reps = [representative_element(F[w]) for F in element_forces]
        ring1 = [representative_element(F[w], first_ring)[0] for F in element_forces]
        segments.append({
            "kind": kind, "s_mm": [round(1e3 * a, 2), round(1e3 * b, 2)],
            "representative_element": [e for e, _ in reps],
            "representative_share": [round(share, 3) for _, share in reps],
            "ring1_representative_element": ring1,
            "contact_side_deg": [
                round(float(np.median(x[w & c])), 2) if (w & c).any() else None
                for x, c in zip(sides, contact)]})
    largest = element_forces.max(axis=2)
    peaks = []
    for n, (before, after) in enumerate(zip(segments, segments[1:])):
        if not (before["kind"] == "narrowing" and after["kind"] == "widening"):
            continue
        windows = concave_peak_windows(s, parts[n][2], profile.period)
        peak = {"s_mm": before["s_mm"][1]}
        for key in ("representative_element", "ring1_representative_element",
                    "contact_side_deg"):
            peak[f"{key}_before_after"] = [list(p) for p in zip(before[key], after[key])]
        for key, values, stat in (("element_force_mean_N", largest, np.mean),
                                  ("element_force_max_N", largest, np.max),
                                  ("total_force_mean_N", total_forces, np.mean)):
            peak[key] = {name: [round(float(stat(v[w])), 4) if w.any() else None
                                for v in values] for name, w in windows.items()}
        peaks.append(peak)
    return {
        "segments": segments, "concave_peaks": peaks,
        "representative_element_changes_at_concave": [
            [x != y for x, y in p["representative_element_before_after"]] for p in peaks],
        "ring1_representative_element_changes_at_concave": [
            [x != y for x, y in p["ring1_representative_element_before_after"]]
            for p in peaks],
        "contact_side_flips_at_concave": [
            [x is not None and y is not None and x * y < 0
             for x, y in p["contact_side_deg_before_after"]] for p in peaks],
        "concave_peak_force_higher_than_before": [
            [None not in (mean_at, mean_before, max_at, max_before)
             and mean_at > mean_before and max_at > max_before
             for mean_at, mean_before, max_at, max_before in zip(
                 p["element_force_mean_N"]["at"], p["element_force_mean_N"]["before"],
                 p["element_force_max_N"]["at"], p["element_force_max_N"]["before"])]
            for p in peaks],
    }


def compute(signals, scenario):
    config = scenario.exploration
    profile = config.object.profile()
    c = config.controller
    finger = finger_signals(signals, scenario)
    mask = exploring_mask(finger, scenario)
    if not mask.any():
        return {"explored": False, "touch_time_s": None}
    errors = contour_errors(finger["s"], finger["width"], profile, mask)
    s = finger["s"][mask]
    centre = true_centre_x_FG(finger, scenario)[mask]
    half = profile.half_width(s)
    surface_errors = [finger["surfaces"][0, mask] - (centre + half),
                      finger["surfaces"][1, mask] - (half - centre)]
    touched = signals["exploration_controller.touched"][:, 0] > 0.5
    t_control = signals["exploration_controller.touched.t"]
    F_true = finger["forces_true"][:, mask]
    return {
        "explored": True,
        "position_source": "forward kinematics of the logged joint angles",
        "contour_rms_error_mm": round(errors["rms_mm"], 4),
        "contour_max_error_mm": round(errors["max_mm"], 4),
        "contour_mean_error_mm": round(
            1e3 * float(np.mean(finger["width"][mask] - profile.width(s))), 4),
        "explored_length_mm": round(errors["explored_length_mm"], 2),
        "surface_rms_error_mm": [round(1e3 * float(np.sqrt(np.mean(e ** 2))), 4)
                                 for e in surface_errors],
        "share_in_band_measured": [
            round(share_in_band(F, c.lower_force, c.upper_force), 4)
            for F in finger["forces_measured"][:, mask]],
        "share_in_band_true": [round(share_in_band(F, c.lower_force, c.upper_force), 4)
                               for F in F_true],
        "mean_true_normal_force_N": [round(float(F.mean()), 4) for F in F_true],
        "peak_true_normal_force_N": [round(float(F.max()), 4) for F in F_true],
        "touch_time_s": float(t_control[touched][0]) if touched.any() else None,
        "share_in_contact_measured": [
            round(float(x.mean()), 4)
            for x in in_contact(finger["element_forces_measured"][:, mask])],
        "share_in_contact_true": [round(float(x.mean()), 4)
                                  for x in F_true > CONTACT_FORCE_N],
        **_stop_metrics(signals, finger, scenario),
        **concave_metrics(s, finger["element_forces_measured"][:, mask],
                          finger["forces_measured"][:, mask],
                          scenario.sensor.make_layout(), profile),
    }


def _stop_metrics(signals, finger, scenario):
    """stop_engaged_time_s, stop_engaged_t_s, stop_engaged_s_mm over the whole run."""
    c = scenario.exploration.controller
    t = signals["exploration_controller.fingertip_targets.t"]
    engaged = stop_engaged(signals["exploration_controller.fingertip_targets"],
                           signals["exploration_controller.flags"], c.dome_radius,
                           c.min_width)
    s_mm = 1e3 * sample_at(finger["t"], finger["s"], t)
    return {"stop_engaged_time_s": round(float(engaged.sum()) * c.period, 3),
            "stop_engaged_t_s": [[round(v, 3) for v in i] for i in intervals(t, engaged)],
            "stop_engaged_s_mm": [[round(v, 2) for v in i] for i in intervals(s_mm, engaged)]}
