"""What every analysis reads from logged signals (sample times t, values per sample):
sampling helpers, the sensors and the shapes of their signals, named views of the
truth and arm-state logs, the object's true motion relative to the fingertips, and the
thresholds the grasp analyses share. Analyses import this module, not one another."""

import numpy as np

from tactile_drake.arm import geometry as geo
from tactile_drake.control.arm_interface import FINGER_Q
from tactile_drake.station.truth_probe import truth_view

SENSORS = geo.SENSOR_NAMES
LIFTED_MM = 20.0  # the object's rise that counts as lifted
DROPPED_SLIP_MM = 10.0  # relative motion to the hand that counts as dropped
# The object's rise above where it stood that counts as off its floor (clear of it): in
# the first 0.1 mm of a lift the block can leave its floor and brush it again.
CLEAR_OF_FLOOR_MM = 2.0

# A sensor's per-element signals: port -> the components of each element's row.
ELEMENT_COMPONENTS = {"measured_forces": ("x", "y", "z"), "true_loads": ("x", "y", "z"),
                      "displacements": ("x", "y")}


def first_time(t, mask):
    """The first time where mask holds, or None."""
    idx = np.flatnonzero(mask)
    return float(t[idx[0]]) if idx.size else None


def rising_edges(mask):
    """(T,) bool: the samples where mask turns true (the first sample when it holds)."""
    mask = np.asarray(mask, bool)
    return mask & ~np.concatenate([[False], mask[:-1]])


def sample_at(t_source, values, t):
    """values sampled at the times t (zero-order hold of the last sample <= t)."""
    i = np.clip(np.searchsorted(t_source, t, side="right") - 1, 0, len(t_source) - 1)
    return values[i]


def read_at_update(t_source, values, t):
    """What a system updating at the times t read of a logged output: the last sample
    stamped before t (the updates at one instant all read the state before them; the
    first sample where none is earlier)."""
    i = np.clip(np.searchsorted(t_source, t, side="left") - 1, 0, len(t_source) - 1)
    return values[i]


def element_signal(signals, sensor, port):
    """(t (T,) s, values (T, N, k)): a sensor's per-element port (ELEMENT_COMPONENTS)
    with each sample's flat row split into its N elements."""
    t = signals[f"{sensor}.{port}.t"]
    k = len(ELEMENT_COMPONENTS[port])
    return t, signals[f"{sensor}.{port}"].reshape(len(t), -1, k)


def truth(signals):
    """(t (T,) s, Truth of (T, 3) arrays by field) of the logged `truth`."""
    return signals["truth.t"], truth_view(signals["truth"])


def dome_force_peaks(true):
    """(the peak normal force per finger, the peak contact force |f| per finger) in N, of
    the plant's force on each dome (FINGER_NAMES order). F1 and F2 bound the normal
    part; |f| adds the friction carrying the weight (a pinch at the friction's limit
    holds m g / 2 per finger along its surface)."""
    peaks = [[float(np.linalg.norm(getattr(true, f"{field}{k}"), axis=1).max())
              for k in geo.FINGER_NAMES] for field in ("fn_W_dome", "f_W_dome")]
    return peaks[0], peaks[1]


def finger_joint_angles(arm_state, finger):
    """(..., 3) joint angles theta1..3 of finger 1 or 2 from logged arm states (rad)."""
    return arm_state[..., FINGER_Q[finger]]


def offset_from_fingertips(signals, start, end):
    """(t (T,) s, r(t) (T, 3) m) over [start, end]: r = p_AG_O - p_AG_M, the object's
    origin relative to M, the midpoint of the two dome centres (the fingertips; the
    hand's FG origin would add the fingers' own sag under load)."""
    t = signals["truth.t"]
    keep = (t >= start) & (t <= end)
    held = truth_view(signals["truth"][keep])
    return t[keep], held.p_AG_O - (held.p_AG_S1 + held.p_AG_S2) / 2


def relative_slip_mm(signals, start, end):
    """(t (T,) s, |r(t) - r(start)| (T,) mm) over [start, end], r from
    offset_from_fingertips."""
    t, r = offset_from_fingertips(signals, start, end)
    return t, np.linalg.norm(r - r[0], axis=1) * 1e3
