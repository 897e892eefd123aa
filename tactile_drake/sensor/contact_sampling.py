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
import functools

import numpy as np

from tactile_drake.contact_summary import dome_contacts
from tactile_drake.sensor.kernels import fan_samples, triangle_samples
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


@functools.lru_cache(maxsize=4)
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
    bary = np.column_stack([1.0 - a.sum(axis=1), a[:, 0], a[:, 1]])
    bary.setflags(write=False)  # shared by the cache
    return bary


def _vertex_table(mesh, field):
    """(V, 4): each vertex's position in W and the field's value there. pydrake 1.51
    has no bulk accessor for a polygon mesh's vertices, so this is two bound calls per
    vertex, as few Python steps around them as possible (map, one bytes join)."""
    n_v = mesh.num_vertices()
    table = np.empty((n_v, 4))
    table[:, :3] = np.frombuffer(b"".join(map(mesh.vertex, range(n_v)))).reshape(-1, 3)
    table[:, 3] = np.fromiter(map(field.EvaluateAtVertex, range(n_v)), float, n_v)
    return table


def fan_triangles(face_data, vertex_table):
    """(A, B, C): the (T, 4) corners of a polygon mesh's faces fanned into triangles,
    each a row of `vertex_table` (position, field value) or the face's centre.

    face_data is PolygonSurfaceMesh.face_data(), [n, v_0, ..., v_{n-1}, n, ...]. Every
    (convex) polygon is fanned about the mean of its vertices; the field is linear over
    the face, so its value there is the mean of the vertex values. Corner A runs over
    each ring, B is its successor, C the centre. The sampler fans in
    kernels.fan_samples; this numpy form is the reference tests check it against."""
    ring, successor, face, bins, sizes = fan_indices(tuple(face_data))
    A, B = vertex_table[ring], vertex_table[successor]
    # One bincount for the four columns: it sums each ring in order from 0.0, as the
    # signals were made (numpy's reductions pair terms differently).
    centre = np.bincount(bins, A.ravel()).reshape(-1, 4)
    centre /= sizes
    return A, B, centre[face]


@functools.lru_cache(maxsize=16)
def fan_indices(face_data):
    """fan_triangles' index arrays for face_data (a tuple; cached, since a contact's
    polygons mostly stay the same from one sample to the next while its vertices
    move): the vertex of each ring entry and of its successor, the face of each,
    the bincount bins (4 face + column) of their rows, and each face's size (F, 1)."""
    data = np.asarray(face_data)
    starts = []
    i = 0
    while i < len(face_data):
        starts.append(i)
        i += face_data[i] + 1
    sizes = data[starts]
    in_ring = np.ones(data.size, dtype=bool)
    in_ring[starts] = False
    # Each ring entry's position in data, and its successor's around the ring.
    position = np.flatnonzero(in_ring)
    successor = position + 1
    successor[np.cumsum(sizes) - 1] = np.array(starts, dtype=int) + 1
    face = np.repeat(np.arange(sizes.size), sizes)
    bins = ((4 * face)[:, None] + np.arange(4)).ravel()
    arrays = (data[position], data[successor], face, bins, sizes[:, None])
    for array in arrays:
        array.setflags(write=False)  # shared by the cache
    return arrays


def sample_dome_contact(contact_results, dome_geometry_id, X_WS, level=2):
    """Samples of every hydroelastic contact on the dome, expressed in S.

    `level` subdivides each (fan) triangle into level² samples of equal area."""
    return sample_contacts(dome_contacts(contact_results, dome_geometry_id), X_WS, level)


def _surface_samples(surface, sign, bary):
    """(p_W (M, 3), pressure (M,), area (M,), n_W (M, 3)) of one contact surface (the
    face normals point into M: out of the dome when the dome is N), the pressure not
    yet clipped at 0. A polygon mesh is fanned as fan_triangles does, in
    kernels.fan_samples."""
    if surface.is_triangle():
        mesh = surface.tri_mesh_W()
        table = _vertex_table(mesh, surface.tri_e_MN())
        elements = [mesh.element(f) for f in range(mesh.num_elements())]
        a, b, c = (np.array([e.vertex(k) for e in elements], dtype=np.int64)
                   for k in range(3))
        return triangle_samples(table, a, table, b, table, c, bary, sign)
    mesh = surface.poly_mesh_W()
    ring, successor, face, _, sizes = fan_indices(tuple(mesh.face_data()))
    return fan_samples(_vertex_table(mesh, surface.poly_e_MN()), ring, successor, face,
                       sizes, bary, sign)


def sample_contacts(contacts, X_WS, level=2):
    """sample_dome_contact of the dome's contacts, as dome_contacts lists them."""
    if not contacts:
        return DomeContactSamples.empty()
    R_SW = X_WS.rotation().inverse()
    p_WS = X_WS.translation()
    bary = _barycentric_grid(level)
    pieces = []
    f_W, m_W_about_S, faces = np.zeros(3), np.zeros(3), 0
    for info, surface, sign in contacts:
        faces += surface.num_faces()
        F = info.F_Ac_W()
        f = sign * F.translational()
        p_WC = np.asarray(surface.centroid())
        f_W += f
        m_W_about_S += sign * F.rotational() + cross(p_WC - p_WS, f)
        piece = _surface_samples(surface, sign, bary)
        if len(piece[1]):
            pieces.append(piece)
    if not pieces:
        return DomeContactSamples.empty()
    if len(pieces) == 1:
        p_WQ, pressure, area, n_W = pieces[0]
    else:
        p_WQ, pressure, area, n_W = (np.concatenate(x) for x in zip(*pieces))
    R = R_SW.matrix()
    p_SQ = (p_WQ - p_WS) @ R.T
    return DomeContactSamples(p_SQ, np.maximum(pressure, 0.0), area, n_W @ R.T, R @ f_W,
                              R @ m_W_about_S, faces)
