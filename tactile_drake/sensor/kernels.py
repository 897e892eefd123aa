"""Compiled (numba) loops for the sensor's per-sample hot path.

One sample works on a few hundred contact samples and a few loaded windows, where
numpy's per-call cost (~2 µs) dominates. Each kernel performs the IEEE operations,
in the order, of the numpy code the signals were first made with (numpy's pairwise
sum; for the window moments this numpy build's einsum lanes; for the 3-term matrix
products the fused multiply-adds of its OpenBLAS, written out with _fma), so on this
machine the signals are bit-identical to those. Another machine's numpy may order its
einsum lanes or BLAS products differently: tests/test_sensor_kernels.py therefore
checks the kernels against numpy references to within rounding, not bit for bit.
numba compiles without fastmath (no reassociation, no fused multiply-add but the
explicit ones). Transcendental
functions (tanh, expm1) stay in numpy: its SIMD versions need not round like libm's.

cache=True keeps the machine code in __pycache__ beside this file (or numba's user
cache dir, or NUMBA_CACHE_DIR) after the first call, which compiles every kernel
once (README, sensor). Where none of those is writable the kernels compile anew in
each process, with a warning, rather than fail at import.
"""

import warnings

import numpy as np
from numba import njit, types
from llvmlite import ir
from numba.extending import intrinsic


def _probe():
    return 0


def _cache_available():
    """Whether numba finds somewhere to write this module's cache."""
    try:
        njit(cache=True)(_probe)
    except RuntimeError as error:  # "cannot cache function ...: no locator available"
        if "no locator" not in str(error):
            raise
        warnings.warn(f"{error}: the sensor kernels compile anew in each process (set "
                      "NUMBA_CACHE_DIR to a writable directory)", RuntimeWarning)
        return False
    return True


_kernel = njit(cache=_cache_available())


@intrinsic
def _fma(typingctx, x, y, z):
    """x * y + z rounded once (LLVM's fma: one instruction where the CPU has it)."""
    def codegen(context, builder, signature, args):
        return builder.fma(*args)
    return types.float64(types.float64, types.float64, types.float64), codegen


# The 3-term products numpy hands to OpenBLAS (this build: its Haswell kernels), as
# they round there (`0.0 +`: BLAS's y = 0 + (...), which turns a -0 into +0). R_SW is
# Drake's matrix, column-major.
@_kernel
def _gemm_entry(a0, a1, a2, b0, b1, b2):
    """An entry of (M, 3) @ R_SW.T for M >= 2 (dgemm: the terms fused in order)."""
    return 0.0 + _fma(a2, b2, _fma(a1, b1, a0 * b0))


@_kernel
def _gemv_entry(a0, a1, a2, b0, b1, b2):
    """An entry of r @ n_bar, r (M, 3) row-major, M >= 2 (dgemv's three-column tail)."""
    return 0.0 + _fma(a2, b2, _fma(a0, b0, a1 * b1))


@_kernel
def _plain_entry(a0, a1, a2, b0, b1, b2):
    """An entry of R_SW @ f (3,), of (1, 3) @ R_SW.T and of (1, 3) @ (3,): unfused."""
    return 0.0 + ((a0 * b0 + a1 * b1) + a2 * b2)


@_kernel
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


@_kernel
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


@_kernel
def _pairwise_block(a, lo, n):
    """numpy's pairwise sum of a block of n <= 128 entries from a[lo], in a's dtype."""
    if n < 8:
        total = -np.zeros(1, a.dtype)[0]
        for i in range(lo, lo + n):
            total += a[i]
        return total
    r = a[lo:lo + 8].copy()
    i = 8
    while i < n - n % 8:
        for j in range(8):
            r[j] += a[lo + i + j]
        i += 8
    total = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))
    for i in range(lo + i, lo + n):
        total += a[i]
    return total


@_kernel
def _pairwise_sum(a, nonzero):
    """numpy's pairwise summation of a contiguous float64 vector (ndarray.sum): blocks
    of up to 128 entries (8 accumulators), the halves of a longer range added.
    Iterative: numba's cache does not reload recursive functions safely. The entries
    from `nonzero` on must be +0 (or a.size): a range of them sums to +0 unread, and
    adding +0 changes no partial sum of non-negative terms."""
    # Post-order walk of the halving tree: tasks (kind, lo, n), kind 0 = sum the
    # range, 1 = add the two sums on top of the value stack.
    tasks = np.empty((128, 3), np.int64)
    values = np.empty(64, a.dtype)
    tasks[0, 0], tasks[0, 1], tasks[0, 2] = 0, 0, a.size
    n_tasks, n_values = 1, 0
    while n_tasks:
        n_tasks -= 1
        kind, lo, n = tasks[n_tasks, 0], tasks[n_tasks, 1], tasks[n_tasks, 2]
        if kind == 1:
            n_values -= 1
            values[n_values - 1] = values[n_values - 1] + values[n_values]
        elif lo >= nonzero:
            values[n_values] = 0.0
            n_values += 1
        elif n <= 128:
            values[n_values] = _pairwise_block(a, lo, n)
            n_values += 1
        else:
            half = n // 2
            half -= half % 8
            tasks[n_tasks, 0] = 1
            tasks[n_tasks + 1, 0], tasks[n_tasks + 1, 1] = 0, lo + half
            tasks[n_tasks + 1, 2] = n - half
            tasks[n_tasks + 2, 0], tasks[n_tasks + 2, 1], tasks[n_tasks + 2, 2] = 0, lo, half
            n_tasks += 3
    return values[0]


@_kernel
def _sample_triangle(A, i, B, j, C, l, bary, sign, p_W, pressure, area, n_W, m):
    """The samples of triangle (A[i], B[j], C[l]) (rows: position in W, field value)
    from p_W[m] on; returns the next m (m again for a degenerate triangle, skipped)."""
    A0, A1, A2, A3 = A[i, 0], A[i, 1], A[i, 2], A[i, 3]
    B0, B1, B2, B3 = B[j, 0], B[j, 1], B[j, 2], B[j, 3]
    C0, C1, C2, C3 = C[l, 0], C[l, 1], C[l, 2], C[l, 3]
    u0, u1, u2 = B0 - A0, B1 - A1, B2 - A2
    v0, v1, v2 = C0 - A0, C1 - A1, C2 - A2
    n0, n1, n2 = u1 * v2 - u2 * v1, u2 * v0 - u0 * v2, u0 * v1 - u1 * v0
    tri_area = 0.5 * np.sqrt((n0 * n0 + n1 * n1) + n2 * n2)
    if not tri_area > 0:
        return m
    twice = 2 * tri_area
    n0, n1, n2 = -sign * n0 / twice, -sign * n1 / twice, -sign * n2 / twice
    k = bary.shape[0]
    share = tri_area / k
    for q in range(k):
        w0, w1, w2 = bary[q, 0], bary[q, 1], bary[q, 2]
        p_W[m, 0] = (w0 * A0 + w1 * B0) + w2 * C0
        p_W[m, 1] = (w0 * A1 + w1 * B1) + w2 * C1
        p_W[m, 2] = (w0 * A2 + w1 * B2) + w2 * C2
        pressure[m] = (w0 * A3 + w2 * C3) + w1 * B3
        area[m] = share
        n_W[m, 0], n_W[m, 1], n_W[m, 2] = n0, n1, n2
        m += 1
    return m


@_kernel
def _to_S(x, m, R_WS, origin):
    """x[:m] = (x[:m] - origin) @ R_SW.T in place, as numpy's matmul rounds it
    (R_SW = R_WS.T)."""
    for i in range(m):
        d0, d1, d2 = x[i, 0] - origin[0], x[i, 1] - origin[1], x[i, 2] - origin[2]
        for j in range(3):
            if m > 1:
                x[i, j] = _gemm_entry(d0, d1, d2, R_WS[0, j], R_WS[1, j], R_WS[2, j])
            else:
                x[i, j] = _plain_entry(d0, d1, d2, R_WS[0, j], R_WS[1, j], R_WS[2, j])


@_kernel
def contact_samples(table, faces, contacts, wrenches, bary, X_WS):
    """contact_sampling.sample_contacts: the samples of the dome's contact surfaces, in
    S: (p_SQ (M, 3), pressure (M,) clipped at 0, area (M,), n_S (M, 3), f_S (3,),
    m_S_So (3,), the number of faces), with f_S and m_S_So 0 when no face has a
    sample.

    table: the surfaces' _vertex_table rows, one after another; faces: their faces,
    one after another, each [n, v_0, ..., v_{n-1}] (a polygon mesh's face_data;
    vertex indices within the surface's own table); contacts (C, 4) int64: each
    surface's first and end entry of faces, its first row of table, and 1 when it is
    a triangle mesh (each face sampled as it is) or 0 (each face fanned about the mean
    of its vertices: fan_triangles); wrenches (C, 10): each surface's sign (+1 when
    the dome is M, -1 when N), F_Ac_W (rotational, translational: get_coeffs) and
    centroid in W;
    bary: _barycentric_grid (K, 3); X_WS: the pose of S, (4, 4)."""
    R_WS, p_WS = X_WS[:3, :3], X_WS[:3, 3].copy()  # (one type for _to_S's origins)
    k = bary.shape[0]
    bound = 0
    for c in range(contacts.shape[0]):  # no more triangles than ring entries
        bound += contacts[c, 1] - contacts[c, 0]
    p_W = np.empty((bound * k, 3))
    pressure = np.empty(bound * k)
    area = np.empty(bound * k)
    n_W = np.empty((bound * k, 3))
    f_W = np.zeros(3)
    m_W = np.zeros(3)
    centre, centre_row = np.empty((1, 4)), np.int64(0)
    # int64, not literal 0s: each distinct argument type compiles _sample_triangle again.
    m = n_faces = np.int64(0)
    for c in range(contacts.shape[0]):
        sign = wrenches[c, 0]
        f0, f1, f2 = sign * wrenches[c, 4], sign * wrenches[c, 5], sign * wrenches[c, 6]
        d0, d1, d2 = (wrenches[c, 7] - p_WS[0], wrenches[c, 8] - p_WS[1],
                      wrenches[c, 9] - p_WS[2])
        f_W[0], f_W[1], f_W[2] = f_W[0] + f0, f_W[1] + f1, f_W[2] + f2
        m_W[0] += sign * wrenches[c, 1] + (d1 * f2 - d2 * f1)
        m_W[1] += sign * wrenches[c, 2] + (d2 * f0 - d0 * f2)
        m_W[2] += sign * wrenches[c, 3] + (d0 * f1 - d1 * f0)
        row = contacts[c, 2]  # the surface's first row of table
        i, end = contacts[c, 0], contacts[c, 1]
        while i < end:
            size = faces[i]
            ring = faces[i + 1:i + 1 + size]
            n_faces += 1
            if contacts[c, 3]:
                m = _sample_triangle(table, row + ring[0], table, row + ring[1], table,
                                     row + ring[2], bary, sign, p_W, pressure, area, n_W, m)
            else:
                # The face's centre, each column summed in ring order from 0.0.
                for col in range(4):
                    centre[0, col] = 0.0
                for v in ring:
                    for col in range(4):
                        centre[0, col] += table[row + v, col]
                for col in range(4):
                    centre[0, col] /= size
                for t in range(size):
                    m = _sample_triangle(table, row + ring[t], table,
                                         row + ring[(t + 1) % size], centre, centre_row, bary,
                                         sign, p_W, pressure, area, n_W, m)
            i += size + 1
    f_S = np.zeros(3)
    m_S_So = np.zeros(3)
    if m:
        for j in range(3):
            f_S[j] = _plain_entry(R_WS[0, j], R_WS[1, j], R_WS[2, j],
                                  f_W[0], f_W[1], f_W[2])
            m_S_So[j] = _plain_entry(R_WS[0, j], R_WS[1, j], R_WS[2, j],
                                     m_W[0], m_W[1], m_W[2])
    for i in range(m):
        if pressure[i] < 0.0:  # numpy.maximum's: NaN stays
            pressure[i] = 0.0
    _to_S(p_W, m, R_WS, p_WS)
    _to_S(n_W, m, R_WS, np.zeros(3))
    return p_W[:m], pressure[:m], area[:m], n_W[:m], f_S, m_S_So, n_faces


# Bound on how far two roundings of a 3-term dot product of unit vectors lie apart
# (each is within 3 eps of the exact value): a larger lead picks the same element.
_DOT_LEAD = 1e-14


@_kernel
def nearest_elements(p_SQ, cos_cap, u_SE_T, cos_clear):
    """DomeLayout.assign_to_elements: (owner (M,), settled). Each point's direction u
    is dotted with every element's (u_SE_T: their directions as columns); the
    nearest is the largest dot, as numpy's argmax of u @ u_SE.T finds it whenever it
    leads the runner-up by more than _DOT_LEAD (BLAS rounds the products its own
    way). settled is False when some point's lead is smaller (or it sits at So):
    then recompute with numpy. A point whose dot with the previous point's element
    exceeds DomeLayout.cos_clear there is that element's without the other dots
    (neighbouring samples mostly share one)."""
    M, n = p_SQ.shape[0], u_SE_T.shape[1]
    owner = np.empty(M, np.int64)
    dot = np.empty(n)
    u_x, u_y, u_z = u_SE_T[0], u_SE_T[1], u_SE_T[2]
    index = -1
    for i in range(M):
        x, y, z = p_SQ[i, 0], p_SQ[i, 1], p_SQ[i, 2]
        norm = np.sqrt((x * x + y * y) + z * z)
        if norm == 0.0:
            return owner, False
        x, y, z = x / norm, y / norm, z / norm
        if not (index >= 0 and (x * u_x[index] + y * u_y[index]) + z * u_z[index]
                > cos_clear[index]):
            for e in range(n):  # a loop of its own, so that it vectorises
                dot[e] = (x * u_x[e] + y * u_y[e]) + z * u_z[e]
            best, runner_up, index = dot[0], -np.inf, 0
            for e in range(1, n):
                if dot[e] > runner_up:
                    if dot[e] > best:
                        best, runner_up, index = dot[e], best, e
                    else:
                        runner_up = dot[e]
            if not best - runner_up > _DOT_LEAD:
                return owner, False
        owner[i] = -1 if z < cos_cap else index
    return owner, True


@_kernel
def _patch_moments(p_SQ, pA, total, n_S, owner, z_SE, f_S, m_S_So):
    """element_loads up to r @ n_bar: (f_pressure (M, 3), r (M, 3), n_bar, a,
    torsion); total: sum(pA); owner: assign_to_elements'. (Scalar code: numba's row
    views cost more than the arithmetic here.)"""
    M = p_SQ.shape[0]
    f_pressure = np.empty((M, 3))
    c0 = c1 = c2 = n0 = n1 = n2 = g0 = g1 = g2 = 0.0
    for i in range(M):
        e, w = owner[i], pA[i]
        if e < 0:  # outside the cap: along the sample's own normal
            z0, z1, z2 = n_S[i, 0], n_S[i, 1], n_S[i, 2]
        else:
            z0, z1, z2 = z_SE[e, 0], z_SE[e, 1], z_SE[e, 2]
        f0, f1, f2 = -w * z0, -w * z1, -w * z2
        f_pressure[i, 0], f_pressure[i, 1], f_pressure[i, 2] = f0, f1, f2
        c0 += w * p_SQ[i, 0]
        c1 += w * p_SQ[i, 1]
        c2 += w * p_SQ[i, 2]
        n0 += w * n_S[i, 0]
        n1 += w * n_S[i, 1]
        n2 += w * n_S[i, 2]
        g0 += f0
        g1 += f1
        g2 += f2
    c0, c1, c2 = c0 / total, c1 / total, c2 / total
    norm = np.sqrt((n0 * n0 + n1 * n1) + n2 * n2)
    n0, n1, n2 = n0 / norm, n1 / norm, n2 / norm
    r = np.empty((M, 3))
    h0 = h1 = h2 = 0.0
    for i in range(M):
        r0, r1, r2 = p_SQ[i, 0] - c0, p_SQ[i, 1] - c1, p_SQ[i, 2] - c2
        r[i, 0], r[i, 1], r[i, 2] = r0, r1, r2
        f0, f1, f2 = f_pressure[i, 0], f_pressure[i, 1], f_pressure[i, 2]
        h0 += r1 * f2 - r2 * f1
        h1 += r2 * f0 - r0 * f2
        h2 += r0 * f1 - r1 * f0
    a = np.array([(f_S[0] - g0) / total, (f_S[1] - g1) / total, (f_S[2] - g2) / total])
    m0 = m_S_So[0] - (c1 * f_S[2] - c2 * f_S[1])
    m1 = m_S_So[1] - (c2 * f_S[0] - c0 * f_S[2])
    m2 = m_S_So[2] - (c0 * f_S[1] - c1 * f_S[0])
    torsion = (n0 * (m0 - h0) + n1 * (m1 - h1)) + n2 * (m2 - h2)
    return f_pressure, r, np.array([n0, n1, n2]), a, torsion


@_kernel
def _element_forces(pA, owner, f_pressure, r, r_along, n_bar, a, torsion, R_S_E):
    """element_loads from r_along = r @ n_bar on: (loads_E (N, 3), f_S_elements
    (N, 3), f_S_unsensed (3,), k * polar moment)."""
    M, n = pA.shape[0], R_S_E.shape[0]
    b0, b1, b2 = n_bar[0], n_bar[1], n_bar[2]
    weighted = np.empty(M)
    for i in range(M):
        p0 = r[i, 0] - r_along[i] * b0
        p1 = r[i, 1] - r_along[i] * b1
        p2 = r[i, 2] - r_along[i] * b2
        weighted[i] = pA[i] * ((p0 * p0 + p1 * p1) + p2 * p2)
    polar_moment = _pairwise_sum(weighted, M)
    k = torsion / polar_moment if polar_moment > 0.0 else 0.0
    a0, a1, a2 = a[0], a[1], a[2]
    # Per-element sums in sample order (bincount's), the unsensed last row.
    f_sums = np.zeros((n + 1, 3))
    for i in range(M):
        r0, r1, r2 = r[i, 0], r[i, 1], r[i, 2]
        e = owner[i] if owner[i] >= 0 else n
        w = pA[i]
        f_sums[e, 0] += f_pressure[i, 0] + w * (a0 + k * (b1 * r2 - b2 * r1))
        f_sums[e, 1] += f_pressure[i, 1] + w * (a1 + k * (b2 * r0 - b0 * r2))
        f_sums[e, 2] += f_pressure[i, 2] + w * (a2 + k * (b0 * r1 - b1 * r0))
    loads_E = np.empty((n, 3))
    for e in range(n):
        for col in range(3):
            loads_E[e, col] = ((R_S_E[e, 0, col] * f_sums[e, 0]
                                + R_S_E[e, 1, col] * f_sums[e, 1])
                               + R_S_E[e, 2, col] * f_sums[e, 2])
        loads_E[e, 2] = -loads_E[e, 2]
    return loads_E, f_sums[:n].copy(), f_sums[n].copy(), k * polar_moment


@_kernel
def element_loads(p_SQ, pressure, area, n_S, f_S, m_S_So, cos_cap, u_SE_T, cos_clear, z_SE,
                  R_S_E, owner):
    """element_loads.element_loads: (loads_E (N, 3), f_S_elements (N, 3), f_S_unsensed
    (3,), owner (M,), torsion_Nm, settled).

    cos_cap, u_SE_T, cos_clear, z_SE, R_S_E: the DomeLayout's; owner: each sample's element, or
    an empty array to find them here (nearest_elements). settled is False when
    nearest_elements defers: then find owner with DomeLayout.assign_to_elements and
    call again (the other results are then not computed)."""
    M, n = p_SQ.shape[0], R_S_E.shape[0]
    pA = pressure * area
    total = _pairwise_sum(pA, M)
    if owner.size != M:
        owner, settled = nearest_elements(p_SQ, cos_cap, u_SE_T, cos_clear)
        if not settled:
            return np.zeros((n, 3)), np.zeros((n, 3)), np.zeros(3), owner, 0.0, False
    if not total > 0.0:  # no pressure (no contact: the common case)
        return np.zeros((n, 3)), np.zeros((n, 3)), np.zeros(3), owner, 0.0, True
    f_pressure, r, n_bar, a, torsion = _patch_moments(p_SQ, pA, total, n_S, owner, z_SE,
                                                      f_S, m_S_So)
    b0, b1, b2 = n_bar[0], n_bar[1], n_bar[2]
    r_along = np.empty(M)  # r @ n_bar
    for i in range(M):
        if M > 1:
            r_along[i] = _gemv_entry(r[i, 0], r[i, 1], r[i, 2], b0, b1, b2)
        else:
            r_along[i] = _plain_entry(r[i, 0], r[i, 1], r[i, 2], b0, b1, b2)
    loads_E, f_S_elements, f_S_unsensed, torsion_Nm = _element_forces(
        pA, owner, f_pressure, r, r_along, n_bar, a, torsion, R_S_E)
    return loads_E, f_S_elements, f_S_unsensed, owner, torsion_Nm, True


@_kernel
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


@_kernel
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
        grey = np.float64(_pairwise_sum(dg, k))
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


@_kernel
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


@_kernel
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


# numpy's PCG64 seeded by SeedSequence (numpy.random.default_rng(entropy)), for the read
# noise of a sample without building a Generator (~30 µs): integer arithmetic, the same
# words on any machine (tests/test_sensor_kernels.py checks them against numpy's).
_M32 = np.uint64(0xFFFFFFFF)
_S16, _S32, _S58, _S63, _ONE = (np.uint64(16), np.uint64(32), np.uint64(58), np.uint64(63),
                                np.uint64(1))
_INIT_A, _MULT_A = np.uint64(0x43b0d7e5), np.uint64(0x931e8875)
_INIT_B, _MULT_B = np.uint64(0x8b51f9dd), np.uint64(0x58f38ded)
_MIX_L, _MIX_R = np.uint64(0xca01f9dd), np.uint64(0x4973f715)
_PCG_MULT_HI, _PCG_MULT_LO = np.uint64(0x2360ED051FC65DA4), np.uint64(0x4385DF649FCCF645)


@_kernel
def _hashmix(value, hash_const):
    """SeedSequence's hashmix: (hashed value, next hash constant), uint32 in uint64."""
    value ^= hash_const
    hash_const = (hash_const * _MULT_A) & _M32
    value = (value * hash_const) & _M32
    return value ^ (value >> _S16), hash_const


@_kernel
def _mix(x, y):
    result = (_MIX_L * x - _MIX_R * y) & _M32
    return result ^ (result >> _S16)


def _wide(builder, hi, lo):
    i128 = ir.IntType(128)
    return builder.or_(builder.shl(builder.zext(hi, i128), ir.Constant(i128, 64)),
                       builder.zext(lo, i128))


def _halves(context, builder, signature, value):
    i64 = ir.IntType(64)
    return context.make_tuple(builder, signature.return_type, [
        builder.trunc(builder.lshr(value, ir.Constant(value.type, 64)), i64),
        builder.trunc(value, i64)])


def _int128_op(name):
    """A uint64 (high, low) pair op of 128-bit integers, in LLVM's i128 (mod 2^128)."""
    def op(typingctx, a_hi, a_lo, b_hi, b_lo):
        def codegen(context, builder, signature, args):
            a, b = _wide(builder, *args[:2]), _wide(builder, *args[2:])
            return _halves(context, builder, signature, getattr(builder, name)(a, b))
        return types.UniTuple(types.uint64, 2)(types.uint64, types.uint64, types.uint64,
                                               types.uint64), codegen
    return intrinsic(op)


_mul128, _add128 = _int128_op("mul"), _int128_op("add")


@_kernel
def _pcg64_step(state):
    """PCG64's LCG step of state [state_hi, state_lo, inc_hi, inc_lo], in place."""
    hi, lo = _mul128(state[0], state[1], _PCG_MULT_HI, _PCG_MULT_LO)
    state[0], state[1] = _add128(hi, lo, state[2], state[3])


@_kernel
def pcg64_state(entropy):
    """[state_hi, state_lo, inc_hi, inc_lo] (uint64) of
    numpy.random.PCG64(numpy.random.SeedSequence(entropy)), entropy given as its uint32
    words (SeedSequence's pool of 4, mixed, then generate_state(4, uint64))."""
    pool = np.zeros(4, np.uint64)
    hash_const = _INIT_A
    for i in range(4):
        word = np.uint64(entropy[i]) if i < entropy.size else np.uint64(0)
        pool[i], hash_const = _hashmix(word, hash_const)
    for i_src in range(4):
        for i_dst in range(4):
            if i_src != i_dst:
                hashed, hash_const = _hashmix(pool[i_src], hash_const)
                pool[i_dst] = _mix(pool[i_dst], hashed)
    for i_src in range(4, entropy.size):
        for i_dst in range(4):
            hashed, hash_const = _hashmix(np.uint64(entropy[i_src]), hash_const)
            pool[i_dst] = _mix(pool[i_dst], hashed)
    words = np.empty(8, np.uint64)
    hash_const = _INIT_B
    for i in range(8):
        value = pool[i % 4] ^ hash_const
        hash_const = (hash_const * _MULT_B) & _M32
        value = (value * hash_const) & _M32
        words[i] = value ^ (value >> _S16)
    seed = np.empty(4, np.uint64)  # generate_state's uint64 view: low word first
    for i in range(4):
        seed[i] = words[2 * i] | (words[2 * i + 1] << _S32)
    # pcg_setseq_128_srandom_r: inc = (seq << 1) | 1; step; state += seed; step.
    state = np.zeros(4, np.uint64)
    state[2] = (seed[2] << _ONE) | (seed[3] >> _S63)
    state[3] = (seed[3] << _ONE) | _ONE
    _pcg64_step(state)
    state[0], state[1] = _add128(state[0], state[1], seed[0], seed[1])
    _pcg64_step(state)
    return state


@_kernel
def _affine_after(A_hi, A_lo, G_hi, G_lo, B_hi, B_lo, H_hi, H_lo):
    """The LCG jump (A, G) followed by (B, H): x -> B (A x + G c) + H c."""
    A_hi, A_lo = _mul128(B_hi, B_lo, A_hi, A_lo)
    G_hi, G_lo = _mul128(B_hi, B_lo, G_hi, G_lo)
    G_hi, G_lo = _add128(G_hi, G_lo, H_hi, H_lo)
    return A_hi, A_lo, G_hi, G_lo


@_kernel
def pcg64_jumps(n, stride):
    """(n, 4) uint64: row i is PCG64's jump by i * stride words, [A_hi, A_lo, G_hi,
    G_lo]: state -> A state + G inc (A = a^d, G = 1 + a + ... + a^(d-1), a the
    multiplier; numpy's advance computes the same map)."""
    zero, one = np.uint64(0), _ONE
    S_hi, S_lo, T_hi, T_lo = zero, one, zero, zero  # the jump by stride
    for _ in range(stride):
        S_hi, S_lo, T_hi, T_lo = _affine_after(S_hi, S_lo, T_hi, T_lo, _PCG_MULT_HI,
                                               _PCG_MULT_LO, zero, one)
    jumps = np.empty((n, 4), np.uint64)
    A_hi, A_lo, G_hi, G_lo = zero, one, zero, zero
    for i in range(n):
        jumps[i, 0], jumps[i, 1], jumps[i, 2], jumps[i, 3] = A_hi, A_lo, G_hi, G_lo
        A_hi, A_lo, G_hi, G_lo = _affine_after(A_hi, A_lo, G_hi, G_lo, S_hi, S_lo, T_hi,
                                               T_lo)
    return jumps


@_kernel
def noise_words(entropy, runs, jumps_fine, jumps_coarse):
    """The 64-bit words w0..w1-1 of each run (w0, w1) of PCG64 seeded like
    numpy.random.default_rng(entropy) (its random_raw after advance(w0)), in an array
    from the runs' first word to their last (words outside the runs unset), and that
    first word. jumps_fine: pcg64_jumps(J, 1); jumps_coarse: pcg64_jumps(., J), as far
    as the last word. A run starts J-word jumps from the seeded state, not a walk."""
    seeded = pcg64_state(entropy)
    inc_hi, inc_lo = seeded[2], seeded[3]
    first, end = runs[0, 0], runs[0, 1]
    for r in range(1, runs.shape[0]):
        first, end = min(first, runs[r, 0]), max(end, runs[r, 1])
    words = np.empty(end - first, np.uint64)
    J = jumps_fine.shape[0]
    for r in range(runs.shape[0]):
        w = runs[r, 0]
        fine, coarse = jumps_fine[w % J], jumps_coarse[w // J]
        A_hi, A_lo, G_hi, G_lo = _affine_after(fine[0], fine[1], fine[2], fine[3],
                                               coarse[0], coarse[1], coarse[2], coarse[3])
        hi, lo = _mul128(A_hi, A_lo, seeded[0], seeded[1])
        G_hi, G_lo = _mul128(G_hi, G_lo, inc_hi, inc_lo)
        hi, lo = _add128(hi, lo, G_hi, G_lo)
        for w in range(runs[r, 0], runs[r, 1]):
            # The LCG step, then the XSL-RR output (random_raw).
            hi, lo = _mul128(hi, lo, _PCG_MULT_HI, _PCG_MULT_LO)
            hi, lo = _add128(hi, lo, inc_hi, inc_lo)
            value = hi ^ lo
            rot = hi >> _S58
            words[w - first] = (value >> rot) | (value << ((np.uint64(64) - rot) & _S63))
    return words, first


@_kernel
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
