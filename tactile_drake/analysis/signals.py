"""Small helpers over logged signals (sample times t, values per sample)."""

import numpy as np


def first_time(t, mask):
    """The first time where mask holds, or None."""
    idx = np.flatnonzero(mask)
    return float(t[idx[0]]) if idx.size else None


def sample_at(t_source, values, t):
    """values sampled at the times t (zero-order hold of the last sample <= t)."""
    i = np.clip(np.searchsorted(t_source, t, side="right") - 1, 0, len(t_source) - 1)
    return values[i]
