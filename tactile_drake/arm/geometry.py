"""Dimensions and frame conventions of the 11-dof arm, shared by the model generator,
the kinematics and the paper's frame chain.

Frames (monogram notation, DESIGN.md §3):
- W   world, z up.
- AG  arm global frame at the shoulder (intersection of the two shoulder joints), welded
      to the torso; x_AG points down along gravity, y_AG forward (= x_W), z_AG = -y_W.
- FG  finger global frame on the hand, midway between the two dome centres; x_FG is the
      open/close direction, z_FG points from the palm along the fingers.
- F1  finger mount frame: R_FG_F1 = R_y(phi1) R_x(phi2) (seed 000 eq. 5); the finger's
      three joints are theta1 (about z_F1), theta2 and theta3 (parallel flexion axes).
- S   sensor frame at the dome centre, z_S along the pole (the distal link's axis).

All lengths in metres.
"""

import math

import numpy as np

# Arm (2 shoulder + 1 elbow + 2 wrist). Shoulder yaw about z_W, then pitch joints about
# -y of the arm plane, so the hand can stay vertical and its yaw is set by the wrist roll.
UPPER_ARM_LENGTH = 0.22
FOREARM_LENGTH = 0.22
WRIST_TO_FG = 0.13  # wrist centre to the FG origin along the hand axis

# Fingers: seed 000 eqs. 5-9 fix the rotation chain; the lengths are ours.
FINGER_BASE_IN_FG = (0.065, 0.0, -0.065)  # finger 1's F1 origin in FG; finger 2 mirrored
FINGER_LINK1_LENGTH = 0.015  # F1 origin to the theta2 axis, along z_F1
FINGER_LINK2_LENGTH = 0.050  # theta2 axis to theta3 axis
FINGER_LINK3_LENGTH = 0.030  # theta3 axis to the dome centre (S origin)
DOME_RADIUS = 0.010

# Each finger joint is driven by a geared micro DC motor (the seeds do not say which; a
# 10 mm class motor has ~1e-8 kg m^2 of rotor and these gearheads ~100:1). Its reflected
# inertia rho^2 I_r = 1e-4 kg m^2 dwarfs the links' own (~1e-5): without it a fingertip
# looks like a few grams to the contact solver, whose friction regularisation then lets a
# held object creep at ~0.15 mm/s under load.
FINGER_ROTOR_INERTIA = 1.0e-8  # kg m^2
FINGER_GEAR_RATIO = 100.0

# Mount angles (phi1, phi2) of seed 000 eq. 5: finger 2 is finger 1 turned half a turn
# about z_FG (R_y(pi) R_x(pi) = R_z(pi)), so both fingers share one joint convention.
FINGER_MOUNT_ANGLES = {1: (0.0, 0.0), 2: (math.pi, math.pi)}
FINGER_NAMES = (1, 2)

# Columns are x_AG, y_AG, z_AG expressed in the torso (= world-aligned) frame.
R_TORSO_AG = np.array([[0.0, 1.0, 0.0],
                       [0.0, 0.0, -1.0],
                       [-1.0, 0.0, 0.0]])

ARM_JOINTS = ("shoulder_yaw", "shoulder_pitch", "elbow", "wrist_pitch", "wrist_roll")


def finger_joint_names(finger):
    """The three joint names of finger 1 or 2, proximal first."""
    return tuple(f"finger{finger}_theta{k}" for k in (1, 2, 3))


ALL_JOINTS = ARM_JOINTS + finger_joint_names(1) + finger_joint_names(2)


def sensor_frame_name(finger):
    return f"finger{finger}_sensor"


SENSOR_NAMES = tuple(sensor_frame_name(k) for k in FINGER_NAMES)  # also the systems' names
