"""Drake's hydroelastic contact → sampled pressure on the dome, in the sensor frame S.

The plant's contact surface is coarse where the dome's mesh is coarse (a 5 mm resolution
hint keeps the plant fast), but its pressure field is linear over each face, so sampling
each face on a finer barycentric grid resolves the pressure over the sensing elements
without making the plant slower. Pure extraction: numpy arrays out, no state.

Conventions: `n_S` points OUT of the dome (toward the object); the object presses the
dome with traction −p·n_S; `f_S` is the contact force ON the dome, `m_S` its moment about
— from Drake's `F_Ac_W`, so the samples and the plant's
wrench are two views of the same contact. `m_S_So` is the plant's moment on the dome
about the dome centre So.
"""

import dataclasses as dc

import numpy as np

from tactile_drake.sensor.vectors import cross


@dc.dataclass
class DomeContactSamples:
    p_SQ: np.ndarray  # (M, 3) m, sample points
    pressure: np.ndarray  # (M,) Pa
    area: np.ndarray  # (M,) m², area each sample stands for
    n_S: np.ndarray  # (M, 3) unit normals, out of the dome
    f_S: np.ndarray  # (3,) N, plant's contact force on the dome
    m_S_So: np.ndarray  # (3,) N·m, plant's moment on the dome about So
    num_faces: int  # faces of the plant's contact surfaces on this dome

    @staticmethod
    def empty():
        z = np.zeros((0, 3))
        return DomeContactSamples(z, np.zeros(0), np.zeros(0), z, np.zeros(3),
                                  np.zeros(3), 0)


def _barycentric_grid(level):
    """Barycentric centroids (K, 3) of the level² sub-triangles of a triangle, equal areas."""
    coords = []
    for i in range(level):
        for j in range(level - i):
            # Upward sub-triangle (i, j), (i+1, j), (i, j+1).
            coords.append(((3 * i + 1) / 3, (3 * j + 1) / 3))
            if i + j < level - 1:  # downward sub-triangle (i+1, j), (i, j+1), (i+1, j+1)
                coords.append(((3 * i + 2) / 3, (3 * j + 2) / 3))
    a = np.array(coords) / level
    return np.column_stack([1.0 - a.sum(axis=1), a[:, 0], a[:, 1]])


def _surface_triangles(surface):
    """(T, 3, 3) triangle vertices in W and (T, 3) pressures at them."""
    if surface.is_triangle():
        mesh, field = surface.tri_mesh_W(), surface.tri_e_MN()
    else:
        mesh, field = surface.poly_mesh_W(), surface.poly_e_MN()
    n_v = mesh.num_vertices()
    V = np.array([mesh.vertex(i) for i in range(n_v)]).reshape(-1, 3)
    e = np.array([field.EvaluateAtVertex(i) for i in range(n_v)])
    if surface.is_triangle():
        idx = np.array([[mesh.element(f).vertex(k) for k in range(3)]
                        for f in range(mesh.num_elements())]).reshape(-1, 3)
        return V[idx], e[idx]
    # face_data: [n, v_0, ..., v_{n-1}, n, ...]. Fan every (convex) polygon about the
    # mean of its vertices; the field is linear over the face, so its value there is the
    # mean of the vertex values.
    data = mesh.face_data()
    a, b, face, sizes = [], [], [], []
    i = 0
    while i < len(data):
        n = data[i]
        ring = data[i + 1:i + 1 + n]
        a += ring
        b += ring[1:] + ring[:1]
        face += [len(sizes)] * n
        sizes.append(n)
        i += n + 1
    a, b, face = np.array(a), np.array(b), np.array(face)
    counts = np.array(sizes, dtype=float)
    C = np.stack([np.bincount(face, V[a, k]) for k in range(3)], axis=1) / counts[:, None]
    e_C = np.bincount(face, e[a]) / counts
    return (np.stack([V[a], V[b], C[face]], axis=1),
            np.column_stack([e[a], e[b], e_C[face]]))


def sample_dome_contact(contact_results, dome_geometry_id, X_WS, level=2):
    """Samples of every hydroelastic contact on the dome, expressed in S.

    `level` subdivides each (fan) triangle into level² samples of equal area."""
    R_SW = X_WS.rotation().inverse()
    p_WS = X_WS.translation()
    bary = _barycentric_grid(level)
    pieces = []
    f_W, m_W_about_S, faces = np.zeros(3), np.zeros(3), 0
    for i in range(contact_results.num_hydroelastic_contacts()):
        info = contact_results.hydroelastic_contact_info(i)
        surface = info.contact_surface()
        if dome_geometry_id == surface.id_M():
            sign = 1.0  # F_Ac_W is on the body of M; the face normal points into M
        elif dome_geometry_id == surface.id_N():
            sign = -1.0
        else:
            continue
        faces += surface.num_faces()
        F = info.F_Ac_W()
        f = sign * F.translational()
        p_WC = np.asarray(surface.centroid())
        f_W += f
        m_W_about_S += sign * F.rotational() + cross(p_WC - p_WS, f)
        tris, values = _surface_triangles(surface)
        if len(tris) == 0:
            continue
        # Face normal points into M; out of the dome when the dome is N.
        n = cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
        area = 0.5 * np.linalg.norm(n, axis=1)
        keep = area > 0
        tris, values, n, area = tris[keep], values[keep], n[keep], area[keep]
        n_W = -sign * n / (2 * area[:, None])
        p_WQ = np.einsum("kv,tvd->tkd", bary, tris).reshape(-1, 3)
        pressure = np.einsum("kv,tv->tk", bary, values).reshape(-1)
        k = len(bary)
        pieces.append((p_WQ, pressure, np.repeat(area / k, k), np.repeat(n_W, k, axis=0)))
    if not pieces:
        return DomeContactSamples.empty()
    p_WQ, pressure, area, n_W = (np.concatenate(x) for x in zip(*pieces))
    R = R_SW.matrix()
    p_SQ = (p_WQ - p_WS) @ R.T
    return DomeContactSamples(p_SQ, np.maximum(pressure, 0.0), area, n_W @ R.T, R @ f_W,
                              R @ m_W_about_S, faces)
