"""Contact sampling and element loads: contact_sampling.sample_contacts' and
element_loads.element_loads' loops."""

import numpy as np

from tactile_drake.sensor.kernels import kernel
from tactile_drake.sensor.kernels.rounding import (gemm_entry, gemv_entry, pairwise_sum,
                                                   plain_entry)


@kernel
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


@kernel
def _to_S(x, m, R_WS, origin):
    """x[:m] = (x[:m] - origin) @ R_SW.T in place, as numpy's matmul rounds it
    (R_SW = R_WS.T)."""
    for i in range(m):
        d0, d1, d2 = x[i, 0] - origin[0], x[i, 1] - origin[1], x[i, 2] - origin[2]
        for j in range(3):
            if m > 1:
                x[i, j] = gemm_entry(d0, d1, d2, R_WS[0, j], R_WS[1, j], R_WS[2, j])
            else:
                x[i, j] = plain_entry(d0, d1, d2, R_WS[0, j], R_WS[1, j], R_WS[2, j])


@kernel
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
            f_S[j] = plain_entry(R_WS[0, j], R_WS[1, j], R_WS[2, j],
                                  f_W[0], f_W[1], f_W[2])
            m_S_So[j] = plain_entry(R_WS[0, j], R_WS[1, j], R_WS[2, j],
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


@kernel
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


@kernel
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


@kernel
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
    polar_moment = pairwise_sum(weighted, M)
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


@kernel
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
    total = pairwise_sum(pA, M)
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
            r_along[i] = gemv_entry(r[i, 0], r[i, 1], r[i, 2], b0, b1, b2)
        else:
            r_along[i] = plain_entry(r[i, 0], r[i, 1], r[i, 2], b0, b1, b2)
    loads_E, f_S_elements, f_S_unsensed, torsion_Nm = _element_forces(
        pA, owner, f_pressure, r, r_along, n_bar, a, torsion, R_S_E)
    return loads_E, f_S_elements, f_S_unsensed, owner, torsion_Nm, True
