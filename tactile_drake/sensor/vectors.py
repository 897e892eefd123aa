"""Row-wise vector helpers for the sensor's hot path (numpy.cross costs ~100 µs of
argument handling on the small arrays of one sample)."""

import numpy as np


def cross(a, b):
    """a × b along the last axis, broadcasting like numpy.cross."""
    a, b = np.asarray(a), np.asarray(b)
    if a.shape == b.shape == (3,):  # Python floats: the same IEEE operations, no array calls
        (a0, a1, a2), (b0, b1, b2) = a.tolist(), b.tolist()
        return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])
    if a.shape == (3,):  # one vector against many: its components as Python floats
        (a0, a1, a2), b0, b1, b2 = a.tolist(), b[..., 0], b[..., 1], b[..., 2]
        out = np.empty(b.shape)
    else:
        a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
        b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
        out = np.empty(a.shape if a.shape == b.shape
                       else np.broadcast_shapes(a.shape, b.shape))
    np.subtract(a1 * b2, a2 * b1, out=out[..., 0])
    np.subtract(a2 * b0, a0 * b2, out=out[..., 1])
    np.subtract(a0 * b1, a1 * b0, out=out[..., 2])
    return out
