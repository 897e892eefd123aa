"""Inverse kinematics of the arm and fingers (closed form, pure numpy), and the joint
vector layout. Drake's own forward kinematics and `InverseKinematics` check these in the
tests; the closed forms are what the 25 ms controllers call, since they cost microseconds.

The arm is a yaw-pitch-pitch-pitch-roll chain (arm_geometry.py): for the hand to point
along gravity the three pitch angles sum to zero, the shoulder yaw aims the arm plane at
the wrist, and the wrist roll sets the yaw of the closing direction x_FG.
"""

import math

import numpy as np

from tactile_drake.arm import geometry as geo

# Desired hand orientation for grasping from the side: fingers point down (z_FG = x_AG),
# they close along the arm's forward axis (x_FG = y_AG), so y_FG = z_AG.
R_AG_FG_GRASP = np.array([[0.0, 0.0, 1.0],
                          [1.0, 0.0, 0.0],
                          [0.0, 1.0, 0.0]])

ARM_JOINT_LIMITS = {  # rad, as written in arm.sdf by scripts/generate_models.py
    "shoulder_yaw": (-math.pi / 2, math.pi / 2),
    "shoulder_pitch": (-math.pi / 2, math.pi * 0.75),
    "elbow": (-0.1, math.pi * 0.9),
    "wrist_pitch": (-math.pi * 0.9, math.pi * 0.9),
    "wrist_roll": (-math.pi, math.pi),
}
FINGER_JOINT_LIMITS = ((-0.5, 0.5), (math.radians(20), math.radians(160)),
                       (math.radians(-10), math.radians(160)))
_ARM_LIMITS = tuple(ARM_JOINT_LIMITS.items())  # (name, (lower, upper)) in joint order
_FINGER_LIMITS = tuple((f"theta{k + 1}", lim) for k, lim in enumerate(FINGER_JOINT_LIMITS))


class UnreachableError(ValueError):
    """A requested position is outside the workspace or the joint limits."""


def arm_ik(p_AG_FG, R_AG_FG=R_AG_FG_GRASP, what="target"):
    """The 5 arm joint angles that put FG's origin at p_AG_FG (m) with orientation R_AG_FG.

    R_AG_FG must have z_FG along x_AG (this arm can only hold the hand vertical and turn
    it about the vertical). Raises UnreachableError naming `what` when out of reach.
    """
    # Floats, not numpy: the controllers call this at 40 Hz, from a cold cache. The
    # torso's rotation is a signed permutation, so these products are exact, as numpy's.
    rows = np.asarray(R_AG_FG, dtype=float).tolist()
    x_FG, z_FG = [row[0] for row in rows], [row[2] for row in rows]  # FG's axes in AG
    if abs(z_FG[0] - 1.0) > 1e-9 or abs(z_FG[1]) > 1e-9 or abs(z_FG[2]) > 1e-9:
        raise UnreachableError(f"{what}: this arm holds z_FG along x_AG (down); "
                               f"got z_FG = {np.array(z_FG)} in AG")
    x, y, h = _torso_from_AG(np.asarray(p_AG_FG, dtype=float).tolist())
    h += geo.WRIST_TO_FG  # the wrist, above FG along the hand axis
    yaw = math.atan2(y, x)
    r = math.hypot(x, y)
    L1, L2 = geo.UPPER_ARM_LENGTH, geo.FOREARM_LENGTH
    cos_elbow = (r * r + h * h - L1 * L1 - L2 * L2) / (2 * L1 * L2)
    if not -1.0 <= cos_elbow <= 1.0:
        raise UnreachableError(
            f"{what}: p_AG = {np.round(np.asarray(p_AG_FG) * 1e3, 1)} mm is out of the "
            f"arm's reach (wrist {math.hypot(r, h) * 1e3:.0f} mm from the shoulder, "
            f"reach {abs(L1 - L2) * 1e3:.0f}-{(L1 + L2) * 1e3:.0f} mm)")
    elbow = math.acos(cos_elbow)
    shoulder_pitch = math.atan2(r, -h) - math.atan2(L2 * math.sin(elbow),
                                                    L1 + L2 * math.cos(elbow))
    wrist_pitch = -(shoulder_pitch + elbow)
    x_FG_T = _torso_from_AG(x_FG)
    wrist_roll = _wrap(math.atan2(x_FG_T[1], x_FG_T[0]) - yaw)
    q = (yaw, shoulder_pitch, elbow, wrist_pitch, wrist_roll)
    _check_limits(q, _ARM_LIMITS, what)
    return np.array(q)


def finger_ik(half_width, what="finger target"):
    """Joint angles (theta1, theta2, theta3) of either finger putting its dome centre at
    x_FG = +-half_width (m) on the FG x axis (finger 1 at +, finger 2 at -; both fingers
    share one joint convention because finger 2 is mounted turned by pi about z_FG)."""
    bx, _, bz = geo.FINGER_BASE_IN_FG
    # Dome centre in the finger's F1 frame (theta1 = 0: the finger's x-z plane).
    px, pz = half_width - bx, -bz - geo.FINGER_LINK1_LENGTH
    L2, L3 = geo.FINGER_LINK2_LENGTH, geo.FINGER_LINK3_LENGTH
    cos3 = (px * px + pz * pz - L2 * L2 - L3 * L3) / (2 * L2 * L3)
    if not -1.0 <= cos3 <= 1.0:
        raise UnreachableError(f"{what}: half width {half_width * 1e3:.1f} mm is out of "
                               "the finger's reach")
    theta3 = math.acos(cos3)  # bend toward the other finger
    theta2 = math.atan2(pz, px) - math.atan2(L3 * math.sin(theta3), L2 + L3 * math.cos(theta3))
    q = (0.0, theta2, theta3)
    _check_limits(q, _FINGER_LIMITS, what)
    return np.array(q)


def joint_targets(p_AG_FG, half_width_1, half_width_2, R_AG_FG=R_AG_FG_GRASP):
    """The 11 joint angles in arm_geometry.ALL_JOINTS order."""
    return np.concatenate([arm_ik(p_AG_FG, R_AG_FG), finger_ik(half_width_1),
                           finger_ik(half_width_2)])


_R_TORSO_AG_ROWS = geo.R_TORSO_AG.tolist()


def _torso_from_AG(v_AG):
    """R_TORSO_AG @ v_AG for a vector of 3 floats, as a list."""
    x, y, z = v_AG
    return [r_x * x + r_y * y + r_z * z for r_x, r_y, r_z in _R_TORSO_AG_ROWS]


def _check_limits(q, named_limits, what):
    for value, (name, (lower, upper)) in zip(q, named_limits):
        if not lower - 1e-9 <= value <= upper + 1e-9:
            raise UnreachableError(
                f"{what}: joint {name} would be {math.degrees(value):.1f} deg, outside its "
                f"limits [{math.degrees(lower):.1f}, {math.degrees(upper):.1f}] deg")


def _wrap(angle):
    return (angle + math.pi) % (2 * math.pi) - math.pi
