"""The paper's frame chain for slippage direction (seed 000 §III, eqs. 3-10).

A sensing element's centroid displacement (dx_i, dy_i), measured in the element's own
tangent frame E, is carried to the sensor frame S (eq. 3), then to the finger global
frame FG (eqs. 4-9), then to the arm global frame AG (eq. 10), where the sign of its
x_AG component tells lifting (+x_AG, x_AG points down along gravity) from ground
contact (-x_AG).

Frames (monogram notation, see tactile_drake/arm_geometry.py):
- E_i  element i's frame: R_S_E = R_z(phi_i) R_y(theta_i) (eq. 3), so z_E is the
       outward dome normal at polar angle theta_i (from the pole z_S) and azimuth phi_i
       (about z_S from x_S); x_E points along increasing theta_i, y_E along increasing
       phi_i. The sensor reports (dx_i, dy_i) along x_E, y_E.
- S    sensor frame at the dome centre, z_S along the pole.
- F1..F5  the finger's intermediate frames of eqs. 5-8, FG the finger global frame.

All functions are pure numpy; angles in radians, displacements in any consistent
length unit (the controllers use metres).
"""

import numpy as np

# Seed 000 eq. 9: the fixed rotation from F5 to the sensor frame S.
R_F5_S = np.array([[0.0, 0.0, 1.0],
                   [-1.0, 0.0, 0.0],
                   [0.0, -1.0, 0.0]])


def R_x(angle):
    """Rotation matrix (3x3) about x by `angle` (rad)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def R_y(angle):
    """Rotation matrix (3x3) about y by `angle` (rad)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def R_z(angle):
    """Rotation matrix (3x3) about z by `angle` (rad)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def element_vectors_to_S(dxy_E, theta, phi):
    """Eq. (3): vectors in the elements' tangent planes (N x 2, along x_E, y_E: centroid
    displacements, or measured shear forces) -> in S (N x 3).

    Uses the expanded matrix of eq. (3), element i at polar angle theta[i] and azimuth
    phi[i] (rad); equal to R_z(phi_i) R_y(theta_i) [dx_i, dy_i, 0].
    """
    dxy_E = np.asarray(dxy_E, dtype=float).reshape(-1, 2)
    theta = np.asarray(theta, dtype=float)
    phi = np.asarray(phi, dtype=float)
    dx, dy = dxy_E[:, 0], dxy_E[:, 1]
    ct, st, cp, sp = np.cos(theta), np.sin(theta), np.cos(phi), np.sin(phi)
    return np.stack([ct * cp * dx - sp * dy,
                     ct * sp * dx + cp * dy,
                     -st * dx], axis=1)


def R_FG_S(phi1, phi2, theta1, theta2, theta3):
    """R_FG_S as the product of eqs. 5-9 (3x3).

    R_FG_S = R_y(phi1) R_x(phi2) R_z(theta1) . R_x(90 deg) R_z(theta2) . R_z(theta3)
             . R_x(90 deg) . R_F5_S
    phi1, phi2: the finger's fixed mount angles (arm_geometry.FINGER_MOUNT_ANGLES);
    theta1..3: its joint angles, proximal first (rad).
    """
    R_FG_F2 = R_y(phi1) @ R_x(phi2) @ R_z(theta1)
    R_F2_F3 = R_x(np.pi / 2) @ R_z(theta2)
    R_F3_F4 = R_z(theta3)
    R_F4_F5 = R_x(np.pi / 2)
    return R_FG_F2 @ R_F2_F3 @ R_F3_F4 @ R_F4_F5 @ R_F5_S


def R_FG_S_paper(phi1, phi2, theta1, theta2, theta3):
    """R_FG_S from the element formulas of eqs. 5 and 9 exactly as printed (3x3).

    Kept beside `R_FG_S` as the reference for the paper's algebra (a test checks that
    both agree). Eqs. 6-8 are intermediate steps whose product eq. 9 prints in full.
    """
    c, s = np.cos, np.sin
    # Eq. (5): R_FG_F2 = [a_ij].
    a11 = c(phi1) * c(theta1) + s(phi1) * s(phi2) * s(theta1)
    a12 = -c(phi1) * s(theta1) + s(phi1) * s(phi2) * c(theta1)
    a13 = s(phi1) * c(phi2)
    a21 = c(phi2) * s(theta1)
    a22 = c(phi2) * c(theta1)
    a23 = -s(phi2)
    a31 = -s(phi1) * c(theta1) + c(phi1) * s(phi2) * s(theta1)
    a32 = s(phi1) * s(theta1) + c(phi1) * s(phi2) * c(theta1)
    a33 = c(phi1) * c(phi2)
    # Eq. (9).
    c23, s23 = c(theta2 + theta3), s(theta2 + theta3)
    return np.array([
        [a12, -a11 * s23 + a13 * c23, a11 * c23 + a13 * s23],
        [a22, -a21 * s23 + a23 * c23, a21 * c23 + a23 * s23],
        [a32, -a31 * s23 + a33 * c23, a31 * c23 + a33 * s23],
    ])


def directions_S(theta, phi):
    """(..., 3): unit vectors in S at polar angle theta and azimuth phi (rad), e.g. the
    elements' outward normals on the dome."""
    return np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi),
                     np.cos(theta)], axis=-1)


def R_AG_S(R_AG_FG, mount, finger_joint_angles):
    """(3, 3): orientation of a finger's sensor frame S in AG, from FG's in AG, the
    finger's mount angles (phi1, phi2) and joint angles (theta1..3) (rad)."""
    return np.asarray(R_AG_FG, dtype=float) @ R_FG_S(*mount, *finger_joint_angles)


def element_displacements_to_AG(dxy_E, theta, phi, finger_joint_angles, mount, R_AG_FG):
    """Eqs. (3)-(10): element displacements of one finger (N x 2) -> d_AG (N x 3).

    Args:
        dxy_E: (N, 2) centroid displacements along each element's x_E, y_E.
        theta, phi: (N,) element polar and azimuth angles in S (rad).
        finger_joint_angles: (theta1, theta2, theta3) of this finger (rad).
        mount: (phi1, phi2) of this finger (rad).
        R_AG_FG: (3, 3) orientation of FG in AG, from the arm's kinematics.
    Returns:
        (N, 3) displacements expressed in AG, same length unit as dxy_E.
    """
    d_S = element_vectors_to_S(dxy_E, theta, phi)
    return d_S @ R_AG_S(R_AG_FG, mount, finger_joint_angles).T
