"""Metrics of an exploration run, computed from its logged signals alone (so `analyze` can
recompute them from signals.npz).

Finger positions are measured: the forward kinematics (the arm's own model) of the
logged joint angles `plant.arm_state` (ideal encoders), every 100 ms. From them:
    s       position along the object of the FG origin: start_s + the distance FG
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
position_source.
"""

import numpy as np
from pydrake.multibody.plant import MultibodyPlant

from tactile_drake import arm_geometry as geo
from tactile_drake.analysis.signals import SENSORS, sample_at
from tactile_drake.control.exploration_arm import SLIDE_DIRECTION_AG
from tactile_drake.control.stiffness import total_normal_force
from tactile_drake.model_package import make_parser

SETTLE_DISTANCE = 0.001  # m slid before the window opens


def reconstruct_contour(fingertip_x1, fingertip_x2, dome_radius):
    """Object surface seen by each finger, as distances from the FG origin (m).

    fingertip_x1, fingertip_x2: (n,) dome-centre x_FG of fingers 1, 2 (m).
    Returns (2, n): x1 - R and -x2 - R, each finger's dome centre minus the dome radius
    (the pole assumed to face the object); their sum is the estimated object width.
    On a slope of angle alpha the dome touches off its pole, which biases that estimate
    outward by about R alpha^2 / 2 (0.23 mm for R = 10 mm on the steepest part of the
    default SinusoidProfile), and the dome's penetration F_k / k biases it inward.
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
    x_FG (n, 2), p_AG_FG (n, 3), width (n,), surfaces (2, n), forces_measured and
    forces_true (2, n), slide_distance (n,), all SI."""
    config = scenario.exploration
    t = signals["plant.arm_state.t"]
    p_AG_FG, x_FG = forward_kinematics(signals["plant.arm_state"][:, :len(geo.ALL_JOINTS)])
    s = config.start_s + (p_AG_FG - config.p_AG_FG_start) @ np.asarray(SLIDE_DIRECTION_AG)
    surfaces = reconstruct_contour(x_FG[:, 0], x_FG[:, 1], config.controller.dome_radius)
    forces = {}
    for kind, port in (("measured", "measured_forces"), ("true", "true_loads")):
        forces[kind] = np.array([
            [total_normal_force(row.reshape(-1, 3))
             for row in sample_at(signals[f"{name}.{port}.t"], signals[f"{name}.{port}"], t)]
            for name in SENSORS])
    slide = sample_at(signals["exploration_arm.slide_distance.t"],
                signals["exploration_arm.slide_distance"][:, 0], t)
    return dict(t=t, s=s, x_FG=x_FG, p_AG_FG=p_AG_FG, width=surfaces.sum(axis=0),
                surfaces=surfaces, forces_measured=forces["measured"],
                forces_true=forces["true"], slide_distance=slide)


def exploring_mask(finger, scenario):
    """The samples of the slide window (see the module docstring)."""
    slide = finger["slide_distance"]
    return (slide > SETTLE_DISTANCE) & (slide < scenario.exploration.explored_length)


def true_centre_x_FG(finger, scenario):
    """x_FG (n,) of the object's centre line: the object lies along SLIDE_DIRECTION_AG
    through p_AG_FG_start, and x_FG = y_AG in the grasp posture."""
    return scenario.exploration.p_AG_FG_start[1] - finger["p_AG_FG"][:, 1]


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
    }
