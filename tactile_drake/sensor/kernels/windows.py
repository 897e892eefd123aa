"""The loaded windows of one sample: spot laws and rendering (optics), the window
moments (image_processing, eqs. 5-9), the calibrated forces (calibration, eq. 2), and
measure_windows, which chains them with the read noise (measurement)."""

import numpy as np

from tactile_drake.sensor.kernels import kernel
from tactile_drake.sensor.kernels.noise import noise_words
from tactile_drake.sensor.kernels.rounding import pairwise_sum


@kernel
def spot_arithmetic(normal, brightening, shearing, tip2, collapse_span, collapse_force,
                    brightness, u_max, reach_margin, radius_step, last_step):
    """optics.spot_laws around its transcendental functions: brightening =
    expm1(-F_z / F_b), shearing = tanh(F_t / F_s) (numpy's). Returns float32
    radius, peak, u_mm and the pixels_within step of the widest reach."""
    n = normal.size
    radius = np.empty(n, np.float32)
    peak = np.empty(n, np.float32)
    u_mm = np.empty((n, 2), np.float32)
    widest = np.float32(-np.inf)
    for i in range(n):
        radius[i] = np.float32(np.sqrt(tip2 + collapse_span * normal[i]
                                       / (normal[i] + collapse_force)))
        peak[i] = np.float32(brightness * -brightening[i])
        u_mm[i, 0] = np.float32(u_max * shearing[i, 0])
        u_mm[i, 1] = np.float32(u_max * shearing[i, 1])
        reach = (radius[i] + reach_margin) + np.hypot(u_mm[i, 0], u_mm[i, 1])
        widest = max(widest, reach)
    return radius, peak, u_mm, min(int(np.ceil(widest / radius_step)), last_step)


@kernel
def render_windows(rows, k, width, radius, peak, u_mm, e_mm, flat_index, n_pixels,
                   draw, draw_start, offset, plain_offset, edge_table, c, c0,
                   edge_reach, clip, background):
    """optics.render_windows' pixels: (L, width) uint8 grey values of the windows of
    elements `rows`, their first k pixels rendered (optics.spot_intensity's law, its
    edge table's nearest entry), the rest and the padding (flat index >= n_pixels)
    at `background`.

    radius, peak, u_mm: optics.spot_laws of the rows' loads; e_mm, flat_index: the
    CameraGeometry's; draw (from flat pixel draw_start) and offset: the read noise
    and its table, or draw of size 0 for no noise, then plain_offset is added
    instead; edge_table, c, c0: spot_intensity's table and constants (float32),
    edge_reach (float32): the radius below which its second edge term counts (for
    every spot, as there); clip: whether lit pixels may leave [0, 255]."""
    windows = np.full((rows.size, width), background, np.uint8)
    second_edge = False
    for i in range(rows.size):
        second_edge |= radius[i] < edge_reach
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


@kernel
def _einsum_dot(x, y):
    """sum(x * y) of two float32 vectors as numpy.einsum takes it (this numpy's
    x86-64-v2 build: four SSE lanes, blocks of 16 products added last to first, no
    fused multiply-add, the lanes summed (0 + 1) + (2 + 3))."""
    n = x.size
    lanes = np.zeros(4, np.float32)
    i = 0
    while n - i >= 16:
        for lane in range(4):
            v = lanes[lane]
            for block in range(3, -1, -1):
                v = x[i + 4 * block + lane] * y[i + 4 * block + lane] + v
            lanes[lane] = v
        i += 16
    while i < n:
        for lane in range(min(4, n - i)):
            lanes[lane] = x[i + lane] * y[i + lane] + lanes[lane]
        i += 4
    return (lanes[0] + lanes[1]) + (lanes[2] + lanes[3])


@kernel
def window_moments(windows, rows, k, increment, e_mm, pixel_area, detection_threshold,
                   n, previous):
    """image_processing.process_windows: (G (n,), detected (n,), centroid_mm (n, 2),
    displacement_mm (n, 2)) from the (L, K) windows of elements `rows`, whose pixels
    from k on are background (dg = 0: k = K when that is not known); previous: the
    previous centroids (n, 2), or (0, 2) for none. The sums skip the zero tail without
    changing a bit: the pairwise sum's subtrees in it are +0, and the einsum's lanes
    are taken over whole blocks of 16 (zero products leave a lane as it is)."""
    G = np.zeros(n)
    detected = np.zeros(n, np.bool_)
    centroid = np.full((n, 2), np.nan)
    K = windows.shape[1]
    k = min(k, K)
    lanes = min(K, -(-k // 16) * 16)
    dg = np.zeros(K, np.float32)
    for i in range(rows.size):
        e = rows[i]
        for p in range(k):
            dg[p] = increment[windows[i, p]]
        grey = np.float64(pairwise_sum(dg, k))
        G_e = grey * pixel_area[e]
        if G_e >= detection_threshold:
            G[e] = G_e
            detected[e] = True
            centroid[e, 0] = np.float64(_einsum_dot(dg[:lanes], e_mm[0, e, :lanes])) / grey
            centroid[e, 1] = np.float64(_einsum_dot(dg[:lanes], e_mm[1, e, :lanes])) / grey
    displacement = np.zeros((n, 2))
    if previous.shape[0]:
        for e in range(n):
            for axis in range(2):
                d = centroid[e, axis] - previous[e, axis]
                displacement[e, axis] = 0.0 if d != d else d
    return G, detected, centroid, displacement


@kernel
def _row_curve(shifted, slope, intercept, offset, first, last, x):
    """calibration.RowCurves at x on the curve with this offset and segment range."""
    v = x + offset
    lo, hi = 0, shifted.size  # searchsorted (left): first entry >= v
    while lo < hi:
        mid = (lo + hi) // 2
        if shifted[mid] < v:
            lo = mid + 1
        else:
            hi = mid
    if v != v:  # NaN sorts last
        lo = shifted.size
    j = min(max(lo - 1, first), last)
    return slope[j] * x + intercept[j]


@kernel
def calibrated_forces(G, centroid, g_shifted, g_slope, g_intercept, g_offset, g_first,
                      g_last, f_shifted, f_slope, f_intercept, f_offset, f_first, f_last):
    """Calibration.forces: (N, 3) (F_x, F_y, F_z) from G (N,) and centroid (N, 2),
    from the RowCurves arrays of g (N curves) and f (2N: x_G rows, then y_G)."""
    n = G.size
    forces = np.zeros((n, 3))
    for e in range(n):
        if not G[e] > 0.0:
            continue
        for axis in range(2):
            row = e + axis * n
            force = _row_curve(f_shifted, f_slope, f_intercept, f_offset[row],
                               f_first[row], f_last[row], centroid[e, axis])
            forces[e, axis] = 0.0 if force != force else force
        forces[e, 2] = _row_curve(g_shifted, g_slope, g_intercept, g_offset[e],
                                  g_first[e], g_last[e], G[e])
    return forces


@kernel
def measure_windows(loads_E, brightening, shearing, entropy, spot, spot32, pixels_within,
                    flat_index, e_mm, pixel_area, n_pixels, noise_offset, word_runs,
                    run_start, jumps_fine, jumps_coarse, edge_table, clip, background,
                    increment, detection_threshold, previous, g_curves, g_offset,
                    g_range, f_curves, f_offset, f_range):
    """measurement.Measurement of the loaded windows alone (read noise that never
    passes the pixel threshold): (forces_E (N, 3), G (N,), detected (N,), centroid_mm
    (N, 2), displacement_mm (N, 2)), every element dark when none is loaded.

    loads_E (N, 3); brightening, shearing: optics.spot_laws' expm1 and tanh terms for
    every element; entropy: the read noise's seed words (pcg64_state), noise_offset
    its table (noise_tables), or of size 0 for no noise, word_runs and run_start
    optics.window_word_runs', jumps_*: noise_words'; spot (float64): tip², the
    collapse span, collapse force, brightness, u_max; spot32 (float32): the reach
    margin, the pixels_within radius step, the noiseless offset and edge_lookup's c,
    c0 and edge reach (render_windows); previous: (N, 2) centroids, or (0, 2);
    g_*, f_*: the calibration's RowCurves ((shifted, slope, intercept) rows, offsets,
    (first, last) rows) of g and f."""
    n = loads_E.shape[0]
    n_loaded = 0
    for e in range(n):
        n_loaded += loads_E[e, 2] > 0.0
    if not n_loaded:
        return (np.zeros((n, 3)), np.zeros(n), np.zeros(n, np.bool_),
                np.full((n, 2), np.nan), np.zeros((n, 2)))
    loaded = np.empty(n_loaded, np.int64)
    normal = np.empty(n_loaded)
    bright = np.empty(n_loaded)
    shear = np.empty((n_loaded, 2))
    i = 0
    for e in range(n):
        if loads_E[e, 2] > 0.0:
            loaded[i], normal[i], bright[i] = e, loads_E[e, 2], brightening[e]
            shear[i, 0], shear[i, 1] = shearing[e, 0], shearing[e, 1]
            i += 1
    draw, start = np.zeros(0, np.uint16), 0
    if noise_offset.size:
        # Only the words (four draws each) of the loaded windows' rows.
        n_runs = 0
        for e in loaded:
            n_runs += run_start[e + 1] - run_start[e]
        runs = np.empty((n_runs, 2), np.int64)
        r = 0
        for e in loaded:
            for q in range(run_start[e], run_start[e + 1]):
                runs[r, 0], runs[r, 1] = word_runs[q, 0], word_runs[q, 1]
                r += 1
        words, first = noise_words(entropy, runs, jumps_fine, jumps_coarse)
        draw, start = words.view(np.uint16), 4 * first
    radius, peak, u_mm, step = spot_arithmetic(
        normal, bright, shear, spot[0], spot[1], spot[2], spot[3], spot[4], spot32[0],
        spot32[1], pixels_within.size - 1)
    k = pixels_within[step]
    windows = render_windows(
        loaded, k, flat_index.shape[1], radius, peak, u_mm, e_mm,
        flat_index, n_pixels, draw, start,
        noise_offset if noise_offset.size else np.zeros(1, np.float32), spot32[2],
        edge_table, spot32[3], spot32[4], spot32[5], clip, background)
    G, detected, centroid, displacement = window_moments(
        windows, loaded, k, increment, e_mm, pixel_area, detection_threshold, n, previous)
    forces = calibrated_forces(
        G, centroid, g_curves[0], g_curves[1], g_curves[2], g_offset, g_range[0],
        g_range[1], f_curves[0], f_curves[1], f_curves[2], f_offset, f_range[0],
        f_range[1])
    return forces, G, detected, centroid, displacement
