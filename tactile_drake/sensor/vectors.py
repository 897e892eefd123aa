"""Row-wise vector helpers for the sensor's hot path (numpy.cross costs ~100 µs of
argument handling on the small arrays of one sample)."""

import numpy as np


def cross(a, b):
    """a × b along the last axis, broadcasting like numpy.cross."""
    a, b = np.asarray(a), np.asarray(b)
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                     a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)
