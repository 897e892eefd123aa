"""The compiled kernels against the numpy code they replace: bit-identical."""

import dataclasses

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw

from tactile_drake.sensor.camera import SPOT_REACH_EDGES, OpticsParams, camera_geometry
from tactile_drake.sensor.dome import DomeLayout, dense_layout
from tactile_drake.sensor.calibration import load_default_calibration, run_calibration
from tactile_drake.sensor.contact_sampling import sample_contacts
from tactile_drake.sensor.element_loads import element_loads
from tactile_drake.sensor.image_processing import process_image, process_windows
from tactile_drake.sensor.kernels import _pairwise_sum, nearest_elements, render_windows
from tactile_drake.sensor.optics import render_image
from tactile_drake.sensor.optics import (edge_lookup, lit_pixels_clip, noise_tables,
                                         read_noise_draws, render_spots, spot_laws)
from tactile_drake.sensor.bench import scaled_optics

OPTICS = OpticsParams()
CASES = [(DomeLayout(), OPTICS),
         (DomeLayout(), dataclasses.replace(OPTICS, read_noise_sigma=0.0)),
         # Noise wide enough that lit pixels clip at 0 and 255.
         (DomeLayout(), dataclasses.replace(OPTICS, read_noise_sigma=12.0,
                                            background_level=20)),
         (dense_layout(164), scaled_optics(dense_layout(164)))]


def random_loads(rng, n):
    loads = np.zeros((n, 3))
    loaded = rng.random(n) < 0.4
    loads[loaded, 2] = 10.0 ** rng.uniform(-3.5, 0.5, loaded.sum())
    loads[loaded, :2] = rng.uniform(-1.5, 1.5, (loaded.sum(), 2))
    return loads


@pytest.mark.parametrize("case", range(len(CASES)))
def test_spot_laws_compiled_is_numpy(case):
    layout, optics = CASES[case]
    geometry = camera_geometry(layout, optics)
    rng = np.random.default_rng(20 + case)
    for _ in range(200):
        loads = random_loads(rng, layout.n_elements)
        load = loads[loads[:, 2] > 0.0]
        if not load.size:
            continue
        compiled = spot_laws(optics, geometry, load)
        reference = spot_laws(optics, geometry, load, compiled=False)
        for a, b in zip(compiled, reference):
            np.testing.assert_array_equal(a, b)
            assert np.asarray(a).dtype == np.asarray(b).dtype


@pytest.mark.parametrize("case", range(len(CASES)))
def test_render_windows_is_render_spots(case):
    layout, optics = CASES[case]
    geometry = camera_geometry(layout, optics)
    size = optics.image_size_px
    rng = np.random.default_rng(case)
    for _ in range(20):
        loads = random_loads(rng, layout.n_elements)
        loaded = np.flatnonzero(loads[:, 2] > 0.0)
        draw, start, offset = np.zeros(0, np.uint16), 0, np.zeros(1, np.float32)
        if optics.read_noise_sigma > 0.0:
            start = int(rng.integers(0, geometry.flat_span[loaded, 0].min() + 1))
            draw = read_noise_draws(rng, size * size + 1, start)
            offset = noise_tables(optics)[0]
        _, index, grey = render_spots(layout, optics, loads, draw if draw.size else None,
                                      start)
        expected = np.full((loaded.size, geometry.flat_index.shape[1]),
                           optics.background_level, dtype=np.uint8)
        expected[:, :index.shape[1]] = np.where(index < size * size, grey,
                                                np.uint8(optics.background_level))
        radius, peak, u_mm, k = spot_laws(optics, geometry, loads[loaded])
        table, c, c0 = edge_lookup(optics)
        windows = render_windows(
            loaded, k, geometry.flat_index.shape[1], radius, peak, u_mm, geometry.e_mm,
            geometry.flat_index, size * size, draw, start, offset,
            np.float32(optics.background_level + 0.5), table, c, c0,
            np.float32(SPOT_REACH_EDGES * optics.spot_edge_mm),
            lit_pixels_clip(optics), np.uint8(optics.background_level))
        np.testing.assert_array_equal(windows, expected)


def test_pairwise_sum_is_numpy_sum():
    rng = np.random.default_rng(0)
    for n in [0, 1, 7, 8, 9, 127, 128, 129, 136, 255, 256, 257, 1000, 4099]:
        a = rng.standard_normal(n) * 10.0 ** rng.uniform(-8, 8, n)
        assert _pairwise_sum(a) == a.sum() or n == 0
        a32 = a.astype(np.float32)
        assert _pairwise_sum(a32) == a32.sum() or n == 0


def assert_same_dicts(compiled, reference):
    assert compiled.keys() == reference.keys()
    for key, value in reference.items():
        np.testing.assert_array_equal(compiled[key], value, err_msg=key)


@pytest.mark.parametrize("case", range(len(CASES)))
def test_process_windows_compiled_is_numpy(case):
    """On whole images (every window, noise included) and on the loaded windows."""
    layout, optics = CASES[case]
    geometry = camera_geometry(layout, optics)
    rng = np.random.default_rng(10 + case)
    previous = None
    for _ in range(8):
        loads = random_loads(rng, layout.n_elements)
        image = render_image(layout, optics, loads, rng)
        assert_same_dicts(process_image(image, layout, optics, previous),
                          process_image_numpy(image, layout, optics, previous))
        loaded = np.flatnonzero(loads[:, 2] > 0.0)
        windows = np.take(np.append(image.ravel(), np.uint8(optics.background_level)),
                          geometry.flat_index[loaded])
        reference = process_windows(windows, loaded, layout, optics, previous,
                                    compiled=False)
        assert_same_dicts(process_windows(windows, loaded, layout, optics, previous),
                          reference)
        previous = reference["centroid_mm"]


def process_image_numpy(image, layout, optics, previous):
    geometry = camera_geometry(layout, optics)
    buffer = np.append(image.ravel(), np.uint8(optics.background_level))
    return process_windows(np.take(buffer, geometry.flat_index), None, layout, optics,
                           previous, compiled=False)


@pytest.mark.parametrize("which", ["default", "dense"])
def test_calibrated_forces_compiled_is_numpy(which):
    if which == "default":
        calibration = load_default_calibration()
    else:
        layout = dense_layout(164)
        calibration = run_calibration(scaled_optics(layout), seed=0, layout=layout,
                                      n_frames=1, n_normal=4, n_shear=2)
    n = calibration.layout.n_elements
    rng = np.random.default_rng(4)
    for _ in range(20):
        # G from 0 to past the last knot, centroids past the knots on both sides.
        G = np.where(rng.random(n) < 0.3, 0.0, rng.uniform(0.0, 1.5, n)
                     * calibration.normal_G_knots[:, -1])
        centroid = rng.uniform(-1.5, 1.5, (n, 2)) * np.abs(
            calibration.shear_centroid_knots[:, :, -1]).T
        centroid[G == 0.0] = np.nan
        centroid[rng.random(n) < 0.05, 1] = np.nan
        np.testing.assert_array_equal(calibration.forces(G, centroid),
                                      calibration.forces(G, centroid, compiled=False))


def random_patch(rng, m):
    """m samples on and around the dome (some outside the cap, one at So)."""
    direction = rng.standard_normal((m, 3))
    direction[:, 2] = np.abs(direction[:, 2]) + 0.3
    p_SQ = 0.01 * direction / np.linalg.norm(direction, axis=1)[:, None]
    if m > 3:
        p_SQ[3] = 0.0
    n_S = p_SQ / np.maximum(np.linalg.norm(p_SQ, axis=1), 1e-12)[:, None]
    return (p_SQ, rng.uniform(0.0, 5e4, m), rng.uniform(1e-8, 1e-7, m), n_S,
            rng.standard_normal(3), 1e-3 * rng.standard_normal(3))


@pytest.mark.parametrize("layout", [DomeLayout(), dense_layout(164)])
def test_element_loads_compiled_is_numpy(layout):
    rng = np.random.default_rng(3)
    for m in [1, 2, 9, 130, 320, 777]:
        patch = random_patch(rng, m)
        compiled = element_loads(layout, *patch)
        reference = element_loads(layout, *patch, compiled=False)
        assert compiled.keys() == reference.keys()
        for key, value in reference.items():
            np.testing.assert_array_equal(compiled[key], value, err_msg=key)


@pytest.mark.parametrize("layout", [DomeLayout(), dense_layout(164)])
def test_nearest_elements_is_assign_to_elements_or_defers(layout):
    rng = np.random.default_rng(8)
    p_SQ = random_patch(rng, 2000)[0][4:]  # not So
    owner, settled = nearest_elements(p_SQ, layout.cos_cap, layout.u_SE_T)
    assert settled
    np.testing.assert_array_equal(owner, layout.assign_to_elements(p_SQ))
    # Midway between two elements (a tie up to rounding), or at So: numpy decides.
    midway = layout.u_SE[1] + layout.u_SE[2]
    for point in (midway, np.zeros(3)):
        assert not nearest_elements(np.vstack([p_SQ[:5], point]), layout.cos_cap,
                                    layout.u_SE_T)[1]


class FakeField:
    def __init__(self, values):
        self.EvaluateAtVertex = lambda v: float(values[v])


class FakeMesh:
    def __init__(self, vertices, face_data):
        self._vertices, self._face_data = vertices, face_data
        # As a triangle mesh: every face's first three vertices.
        self._triangles, i = [], 0
        while i < len(face_data):
            self._triangles.append(face_data[i + 1:i + 4])
            i += face_data[i] + 1

    def num_elements(self):
        return len(self._triangles)

    def element(self, f):
        return type("Triangle", (), {"vertex": lambda _, k: self._triangles[f][k]})()

    def num_vertices(self):
        return len(self._vertices)

    def vertex(self, v):
        return self._vertices[v]

    def face_data(self):
        return self._face_data


class FakeContact:
    """The parts of a Drake HydroelasticContactInfo and polygon ContactSurface that
    sample_contacts reads."""

    def __init__(self, rng, n_faces, triangles=False):
        self.triangles = triangles
        vertices = list(rng.uniform(-0.01, 0.01, (3 * n_faces + 6, 3)))
        face_data = []
        for _ in range(n_faces):
            size = int(rng.integers(3, 7))
            face_data += [size, *rng.choice(len(vertices), size, replace=False).tolist()]
        vertices[1] = vertices[0]  # a repeated vertex: some degenerate fan triangles
        self.mesh = FakeMesh(vertices, face_data)
        self.field = FakeField(rng.uniform(-1e3, 1e5, len(vertices)))
        self.wrench = (rng.standard_normal(3), 1e-3 * rng.standard_normal(3))
        self.centre = rng.uniform(-0.01, 0.01, 3)

    def is_triangle(self):
        return self.triangles

    def poly_mesh_W(self):
        return self.mesh

    def poly_e_MN(self):
        return self.field

    tri_mesh_W, tri_e_MN = poly_mesh_W, poly_e_MN

    def num_faces(self):
        return len(self.mesh._face_data)

    def centroid(self):
        return self.centre

    def F_Ac_W(self):
        wrench = type("Wrench", (), {})()
        wrench.translational = lambda: self.wrench[0]
        wrench.rotational = lambda: self.wrench[1]
        return wrench


def test_sample_contacts_compiled_is_numpy():
    rng = np.random.default_rng(5)
    X_WS = RigidTransform(RollPitchYaw(0.3, -0.2, 1.1), [0.01, -0.02, 0.3])
    for n_faces, level, triangles in [(1, 1, False), (5, 2, False), (24, 2, False),
                                      (60, 3, False), (24, 2, True)]:
        contacts = [(fake, fake, sign) for fake, sign in
                    [(FakeContact(rng, n_faces, triangles), 1.0),
                     (FakeContact(rng, 3, triangles), -1.0)]]
        compiled = sample_contacts(contacts, X_WS, level)
        reference = sample_contacts(contacts, X_WS, level, compiled=False)
        for field in dataclasses.fields(reference):
            np.testing.assert_array_equal(getattr(compiled, field.name),
                                          getattr(reference, field.name), field.name)
