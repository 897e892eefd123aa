"""Metrics of the push run (seed 001 Figs. 7-8), from its logged signals and the scenario
alone.

Each element's displacement under the push, Delta_i, is the change of its centroid from
before the push to the force's plateau: the sensor's per-sample displacements summed
into a centroid track (eqs. 8-9 undone), averaged over the BASELINE_S before start_s
and over the second half of the hold, and differenced (the averages cut the read noise).

Everything is compared in the arm frame AG: Delta_i is carried from the element frame
E_i to AG (seed 000 eqs. 3-10) with the finger's pose at start_s, and so are the
elements' outward normals n_i and positions p_i on the dome. Loaded elements are those
whose mean measured F_z before the push is at least LOADED_FORCE_N.

Centre case: the deviation of element i is the angle between Delta_i and the force
direction projected into its tangent plane, f_t,i = u - (u . n_i) n_i (u the unit force
direction in AG), over the loaded elements that moved (|Delta_i| >= MIN_DISPLACEMENT_M).

Edge case: per finger, the patch centre c is the F_z-weighted mean of the loaded
elements' positions and n_c their F_z-weighted mean normal; the tangential direction
at element i is t_i = s n_c x (p_i - c) / |...|, with s = sign(n_c . n_c of finger 1)
so that both fingers' senses are about one axis. Element i is tangential if
|cos(Delta_i, t_i)| >= cos(TANGENTIAL_TOLERANCE_DEG), with sense sign(Delta_i . t_i).
The rotational coherence is the share of the loaded elements away from the patch centre
(distance in the tangent plane >= CENTRE_RADIUS_M, where t_i is defined) that are
tangential with the majority sense.
"""

import numpy as np

from tactile_drake.arm import geometry as geo
from tactile_drake.arm import frames
from tactile_drake.analysis.signals import (SENSORS, element_signal, finger_joint_angles,
                                            relative_slip_mm, sample_at)

BASELINE_S = 1.0
LOADED_FORCE_N = 0.02
MIN_DISPLACEMENT_M = 0.5e-6
CENTRE_RADIUS_M = 1.0e-3
TANGENTIAL_TOLERANCE_DEG = 45.0


def finger_pose(signals, finger, t):
    """(R_AG_FG (3, 3), finger joint angles (3,) rad) logged at time t."""
    R = sample_at(signals["arm_interface.R_AG_FG.t"], signals["arm_interface.R_AG_FG"], t)
    q = sample_at(signals["plant.arm_state.t"], signals["plant.arm_state"], t)
    return R.reshape(3, 3), finger_joint_angles(q, finger)


def element_displacements_under_push(signals, scenario, finger):
    """(Delta_E (N, 2) m along x_E, y_E; mean F_z before the push (N,) N)."""
    push, name = scenario.push, SENSORS[finger - 1]
    t, d = element_signal(signals, name, "displacements")
    F_z = element_signal(signals, name, "measured_forces")[1][:, :, 2]
    track = np.cumsum(d, axis=0)
    before = (t >= push.start_s - BASELINE_S) & (t < push.start_s)
    plateau = (t >= push.end_s - push.hold_s / 2) & (t < push.end_s)
    if not before.any() or not plateau.any():
        raise ValueError("push metrics: no sensor samples before the push or on its "
                         "plateau; is the run long enough?")
    return track[plateau].mean(axis=0) - track[before].mean(axis=0), F_z[before].mean(axis=0)


def finger_geometry_AG(signals, scenario, finger):
    """(Delta_AG, n_AG, p_AG, F_z) of one finger's elements: displacements under the
    push, outward normals, positions relative to the dome centre (m), all in AG, and the
    mean normal force before the push (N)."""
    layout = scenario.sensor.make_layout()
    delta_E, F_z = element_displacements_under_push(signals, scenario, finger)
    R_AG_FG, joints = finger_pose(signals, finger, scenario.push.start_s)
    mount = geo.FINGER_MOUNT_ANGLES[finger]
    delta_AG = frames.element_displacements_to_AG(delta_E, layout.theta, layout.phi,
                                                  joints, mount, R_AG_FG)
    R_AG_S = frames.R_AG_S(R_AG_FG, mount, joints)
    return delta_AG, layout.R_S_E[:, :, 2] @ R_AG_S.T, layout.p_SE @ R_AG_S.T, F_z


def direction_deviations_deg(delta_AG, n_AG, u_AG):
    """Angle (deg) between each Delta_i and u projected into element i's tangent plane."""
    f_t = u_AG - (n_AG @ u_AG)[:, None] * n_AG
    cos = np.sum(delta_AG * f_t, axis=1) / (np.linalg.norm(delta_AG, axis=1)
                                             * np.linalg.norm(f_t, axis=1))
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


def tangential_cosines(delta_AG, n_AG, p_AG, F_z, axis_AG):
    """(cos(Delta_i, t_i), eligible) for one finger's loaded elements (module docstring):
    t_i about the patch centre, its sense taken about axis_AG; eligible marks the
    elements at least CENTRE_RADIUS_M from the centre."""
    w = F_z / F_z.sum()
    c = w @ p_AG
    n_c = w @ n_AG
    n_c /= np.linalg.norm(n_c)
    r = p_AG - c
    r_perp = r - (r @ n_c)[:, None] * n_c
    eligible = np.linalg.norm(r_perp, axis=1) >= CENTRE_RADIUS_M
    t = np.sign(n_c @ axis_AG) * np.cross(n_c, r_perp)
    cos = np.zeros(len(F_z))
    t_norm = np.linalg.norm(t, axis=1) * np.linalg.norm(delta_AG, axis=1)
    ok = eligible & (t_norm > 0)
    cos[ok] = np.sum(delta_AG[ok] * t[ok], axis=1) / t_norm[ok]
    return cos, eligible


def rotational_coherence(cosines):
    """Share of elements tangential (|cos| >= cos(tolerance)) with the majority sense."""
    cosines = np.asarray(cosines, dtype=float)
    if cosines.size == 0:
        return None
    tangential = np.abs(cosines) >= np.cos(np.radians(TANGENTIAL_TOLERANCE_DEG))
    senses = np.sign(cosines[tangential])
    common = 1.0 if senses.sum() >= 0 else -1.0
    return float(np.count_nonzero(senses == common) / cosines.size)


def object_rotation_deg(signals, start, end):
    """The object's true rotation angle (deg) from start to end, from its logged
    quaternion (the first 4 entries of its free-body state)."""
    t = signals["plant.object_state.t"]
    q0 = sample_at(t, signals["plant.object_state"], start)[:4]
    q1 = sample_at(t, signals["plant.object_state"], end)[:4]
    return float(np.degrees(2 * np.arccos(min(1.0, abs(q0 @ q1)))))


def compute(signals, scenario):
    push = scenario.push
    u_AG = np.asarray(push.direction_AG, dtype=float)
    u_AG /= np.linalg.norm(u_AG)
    per_finger, deviations, cosines, axis = {}, [], [], None
    for finger in geo.FINGER_NAMES:
        delta, n, p, F_z = finger_geometry_AG(signals, scenario, finger)
        loaded = F_z >= LOADED_FORCE_N
        moved = loaded & (np.linalg.norm(delta, axis=1) >= MIN_DISPLACEMENT_M)
        finger_deviations = direction_deviations_deg(delta[moved], n[moved], u_AG)
        if axis is None and loaded.any():
            axis = (F_z[loaded] / F_z[loaded].sum()) @ n[loaded]
        finger_cosines = np.zeros(0)
        if loaded.any():
            cos, eligible = tangential_cosines(delta[loaded], n[loaded], p[loaded],
                                               F_z[loaded], axis)
            finger_cosines = cos[eligible]
        deviations.extend(finger_deviations)
        cosines.extend(finger_cosines)
        per_finger[f"finger{finger}"] = {
            "loaded_elements": np.flatnonzero(loaded).tolist(),
            "displacements_AG_um": np.round(delta[loaded] * 1e6, 3).tolist(),
            "direction_deviation_deg": np.round(finger_deviations, 1).tolist(),
            "rotational_coherence": rotational_coherence(finger_cosines),
        }
    _, slip = relative_slip_mm(signals, push.start_s, push.end_s)
    return {
        "fingers": per_finger,
        "n_loaded_elements": sum(len(f["loaded_elements"]) for f in per_finger.values()),
        "mean_direction_deviation_deg": float(np.mean(deviations)) if deviations else None,
        "rotational_coherence": rotational_coherence(cosines),
        "object_rotation_deg": object_rotation_deg(signals, push.start_s, push.end_s),
        "object_slip_mm": float(slip.max()),
        "peak_push_force_N": float(np.linalg.norm(signals["push.f_AG"], axis=1).max()),
    }
