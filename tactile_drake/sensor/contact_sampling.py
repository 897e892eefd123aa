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

from tactile_drake.sensor.contact_filter import dome_contacts
from tactile_drake.sensor.kernels.contact import contact_samples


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
    kernels.contact.contact_samples; this numpy form is the reference tests check it
    against."""
    data = np.asarray(face_data)
    starts = []
    i = 0
    while i < data.size:
        starts.append(i)
        i += data[i] + 1
    sizes = data[starts]
    in_ring = np.ones(data.size, dtype=bool)
    in_ring[starts] = False
    # Each ring entry's position in data, and its successor's around the ring.
    position = np.flatnonzero(in_ring)
    successor = position + 1
    successor[np.cumsum(sizes) - 1] = np.array(starts, dtype=int) + 1
    face = np.repeat(np.arange(sizes.size), sizes)
    A, B = vertex_table[data[position]], vertex_table[data[successor]]
    centre = np.zeros((sizes.size, 4))
    np.add.at(centre, face, A)
    return A, B, (centre / sizes[:, None])[face]


def sample_dome_contact(contact_results, dome_geometry_id, X_WS, level=2):
    """Samples of every hydroelastic contact on the dome, expressed in S.

    `level` subdivides each (fan) triangle into level² samples of equal area."""
    return sample_contacts(dome_contacts(contact_results, dome_geometry_id), X_WS, level)


def _faces(surface):
    """(mesh, field, faces, 1 for a triangle mesh else 0): faces as face_data lists
    them, [n, v_0, ..., v_{n-1}, ...]."""
    if surface.is_triangle():
        mesh = surface.tri_mesh_W()
        faces = []
        for f in range(mesh.num_elements()):
            element = mesh.element(f)
            faces += (3, element.vertex(0), element.vertex(1), element.vertex(2))
        return mesh, surface.tri_e_MN(), faces, 1
    mesh = surface.poly_mesh_W()
    return mesh, surface.poly_e_MN(), mesh.face_data(), 0


def sample_contacts(contacts, X_WS, level=2):
    """sample_dome_contact of the dome's contacts, as dome_contacts lists them: the
    surfaces read here, sampled in kernels.contact.contact_samples (the face normals point
    into M: out of the dome when the dome is N)."""
    if not contacts:
        return DomeContactSamples.empty()
    tables, faces, rows, wrenches, n_vertices = [], [], [], [], 0
    for info, surface, sign in contacts:
        mesh, field, face_data, triangles = _faces(surface)
        F = info.F_Ac_W()  # get_coeffs: (rotational, translational)
        rows.append((len(faces), len(faces) + len(face_data), n_vertices, triangles))
        wrenches.append(np.concatenate([[sign], F.get_coeffs(), surface.centroid()]))
        tables.append(_vertex_table(mesh, field))
        faces += face_data
        n_vertices += len(tables[-1])
    p_SQ, pressure, area, n_S, f_S, m_S_So, n_faces = contact_samples(
        tables[0] if len(tables) == 1 else np.concatenate(tables),
        np.array(faces, dtype=np.int64), np.array(rows, dtype=np.int64),
        wrenches[0][None] if len(wrenches) == 1 else np.array(wrenches),
        _barycentric_grid(level), X_WS.GetAsMatrix4())
    if not pressure.size:
        return DomeContactSamples.empty()
    return DomeContactSamples(p_SQ, pressure, area, n_S, f_S, m_S_So, n_faces)
