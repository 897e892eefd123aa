"""The finger controller's exchangeable rules, each a pure decision on fixed inputs: when
to release (the papers' slip direction, or a baseline without the frame chain or without
touch) and how to grip (the papers' classified grasp force, or a fixed one). The state
machine (finger_controller.step) picks one of each by the config's `release` and `grip`.

Release rules, asked while watching for the ground (RELEASE_WATCH):
    slip_direction  seed 000 §IV step 5: the selected slip, taken to AG, points toward
                    -x_AG (the ground pushes the object up in the grip)
    force_drop      the grip's measured load falls: the summed normal force or the summed
                    carried shear of both fingers drops by a fraction below its value when
                    the watch started (the ground takes the load); no frame chain
    known_height    no touch: the hand has descended to where the ground is believed to be,
                    the hand's x_AG at grasp (the object stood on the floor there) minus
                    the believed table height
Grip rules:
    classified      seed 001 §IV: the stiffness class sets the grasp force (F1 or the firm
                    target) and the re-push speed ratio; slip and a short shear margin
                    re-push while holding
    fixed           one grasp force for every object, re-push at v_p x 1, and no re-push on
                    slip or margin while holding (only the top-up to the grasp force)
"""

import numpy as np

RELEASE_RULES = ("slip_direction", "force_drop", "known_height")
GRIP_RULES = ("classified", "fixed")


def slip_direction_release(slip_AG, threshold):
    """Release when either finger's selected slip in AG, slip_AG (2, 3) m, has an x_AG
    component below -threshold (m)."""
    return bool(np.any(slip_AG[:, 0] < -threshold))


def grip_load(forces, shear):
    """The grip's load [sum of F_k, sum of T_k] (N) from each finger's total measured
    normal force F_k (2,) and carried shear T_k (2,)."""
    return np.array([np.sum(forces), np.sum(shear)])


def force_drop_release(load, reference, fraction):
    """Release when either component of the grip's load (2,) N has fallen below
    (1 - fraction) x its reference (2,) N, the load when the watch started."""
    return bool(np.any(np.asarray(load) < (1.0 - fraction) * np.asarray(reference)))


def known_height_release(x_AG_hand, x_AG_at_grasp, believed_height):
    """Release when the hand's x_AG (m, down) has reached x_AG_at_grasp - believed_height:
    the believed table top (m above the floor the object stood on at grasp)."""
    return bool(x_AG_hand >= x_AG_at_grasp - believed_height)


def grip_setpoint(grip, stiffness_class_force, fixed_force, velocity_ratio):
    """(grasp force N, re-push velocity ratio) of a grip rule: `classified` takes the
    class's force and the classifier's ratio, `fixed` the fixed force and ratio 1."""
    if grip == "fixed":
        return fixed_force, 1.0
    return stiffness_class_force, velocity_ratio


def repushes_on_slip(grip):
    """Whether the grip re-pushes on slip or a short shear margin while holding."""
    return grip == "classified"
