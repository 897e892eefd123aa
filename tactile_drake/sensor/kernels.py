"""Compiled (numba) loops for the sensor's per-sample hot path.

One sample works on a few hundred contact samples and a few loaded windows, where
numpy's per-call cost (~2 µs) dominates. Each kernel here performs the same IEEE
operations, in the same order, as the numpy reference it replaces (named in its
docstring; tests/test_sensor_kernels.py checks bit-identity), so the signals do
not change. numba compiles without fastmath (no reassociation, no fused
multiply-add), and cache=True keeps the machine code beside this file after the
first call. Transcendental functions (tanh, expm1) stay in numpy: its SIMD
versions need not round like libm's.
"""

import numpy as np
from numba import njit


@njit(cache=True)
def render_windows(rows, k, width, radius, peak, u_mm, e_mm, flat_index, n_pixels,
                   draw, draw_start, offset, plain_offset, edge_table, c, c0,
                   second_edge, clip, background):
    """optics.render_spots + measurement's window assembly: (L, width) uint8 grey
    values of the windows of elements `rows`, their first k pixels rendered, the
    rest and the padding (flat index >= n_pixels) at `background`.

    radius, peak, u_mm: optics.spot_laws of the rows' loads; e_mm, flat_index: the
    CameraGeometry's; draw (from flat pixel draw_start) and offset: the read noise
    and its table, or draw of size 0 for no noise, then plain_offset is added
    instead; edge_table, c, c0, second_edge: spot_intensity's table and constants
    (float32) and whether the second edge term counts; clip: whether lit pixels
    may leave [0, 255]."""
    windows = np.full((rows.size, width), background, np.uint8)
    last_entry = edge_table.size - 1
    last_draw = draw.size - 1
    minus_c = -c
    for i in range(rows.size):
        e = rows[i]
        ux, uy, b = u_mm[i, 0], u_mm[i, 1], peak[i]
        rho_c = radius[i] * c
        upper, lower = rho_c + c0, c0 - rho_c
        for p in range(k):
            index = flat_index[e, p]
            if index >= n_pixels:
                continue
            dx = e_mm[0, e, p] - ux
            dy = e_mm[1, e, p] - uy
            d = np.sqrt(dx * dx + dy * dy)
            t = d * minus_c
            j = min(max(np.int32(t + upper), 0), last_entry)
            lit = edge_table[j]
            if second_edge:
                j = min(max(np.int32(t + lower), 0), last_entry)
                lit = lit - edge_table[j]
            lit = lit * b
            if last_draw >= 0:
                lit = lit + offset[draw[min(max(index - draw_start, 0), last_draw)]]
            else:
                lit = lit + plain_offset
            if clip:
                lit = min(max(lit, np.float32(0.0)), np.float32(255.0))
            windows[i, p] = np.uint8(lit)
    return windows
