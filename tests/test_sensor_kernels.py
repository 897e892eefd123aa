"""The compiled kernels against numpy references and independent expectations.

On this machine the kernels reproduce numpy's summation order bit for bit (the
signals do not change); another machine's numpy may order its einsum lanes or BLAS
products otherwise, so float results are compared to within rounding: float64 ones
to rtol 1e-12 and their summation bound (M eps of the quantity's scale, M the terms
summed), the float32 window sums to theirs. Integer results (grey values, owners,
the pixels a spot reaches) are exact: they come from element-wise IEEE arithmetic,
correctly rounded on any machine, or from a documented tie rule.
"""

import dataclasses
import math
import warnings

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw

from tactile_drake.sensor import kernels
from benchmarking.sensor_bench import scaled_optics
from tactile_drake.sensor.calibration import load_default_calibration, run_calibration
from tactile_drake.sensor.camera import OpticsParams, camera_geometry
from tactile_drake.sensor.contact_sampling import (_barycentric_grid, _vertex_table,
                                                   fan_triangles, sample_contacts)
from tactile_drake.sensor.dome import DomeLayout, dense_layout
from tactile_drake.sensor.element_loads import element_loads
from tactile_drake.sensor.image_processing import (increment_table, process_image,
                                                   process_windows)
from tactile_drake.sensor.kernels.contact import nearest_elements
from tactile_drake.sensor.kernels.noise import noise_words, pcg64_jumps
from tactile_drake.sensor.kernels.rounding import pairwise_sum
from tactile_drake.sensor.measurement import entropy_words
from tactile_drake.sensor.optics import (NO_DRAWS, contact_brightness, lit_pixels_clip,
                                         noise_tables, read_noise_draws, render_image,
                                         render_windows, shear_displacement_mm,
                                         spot_intensity, spot_laws, spot_radius_mm,
                                         window_word_runs)

EPS = np.finfo(float).eps
EPS32 = float(np.finfo(np.float32).eps)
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
def test_spot_laws_are_the_three_laws(case):
    layout, optics = CASES[case]
    geometry = camera_geometry(layout, optics)
    rng = np.random.default_rng(20 + case)
    for _ in range(50):
        load = random_loads(rng, layout.n_elements)
        load = load[load[:, 2] > 0.0]
        radius, peak, u_mm, k = spot_laws(optics, geometry, load)
        assert radius.dtype == peak.dtype == u_mm.dtype == np.float32
        # float64 laws rounded to float32: within an ulp or two of the kernel's.
        for got, law in ((radius, spot_radius_mm(load[:, 2], optics)),
                         (peak, contact_brightness(load[:, 2], optics)),
                         (u_mm, shear_displacement_mm(load[:, :2], optics))):
            np.testing.assert_allclose(got, law.astype(np.float32), rtol=2 * EPS32,
                                       atol=2 * EPS32 * np.abs(law).max())
        # Pixels are sorted by radius: k covers the widest spot's reach.
        reach = optics.spot_reach_mm(radius) + np.hypot(u_mm[:, 0], u_mm[:, 1])
        step = min(math.ceil(reach.max() / geometry.radius_step_mm),
                   geometry.pixels_within.size - 1)
        assert k == geometry.pixels_within[step]


def reference_windows(layout, optics, loads, loaded, draw, start):
    """render_windows in numpy: spot_intensity at each pixel of the first k."""
    geometry = camera_geometry(layout, optics)
    radius, peak, u_mm, k = spot_laws(optics, geometry, loads[loaded])
    index = geometry.flat_index[loaded, :k]
    e_x, e_y = geometry.e_mm[:, loaded, :k]
    dx, dy = e_x - u_mm[:, :1], e_y - u_mm[:, 1:]
    lit = spot_intensity(np.sqrt(dx * dx + dy * dy), radius[:, None], optics,
                         peak[:, None])
    if draw.size:
        lit += noise_tables(optics)[0][draw[np.clip(index - start, 0, draw.size - 1)]]
    else:
        lit += np.float32(optics.background_level + 0.5)
    if lit_pixels_clip(optics):
        lit = np.clip(lit, np.float32(0.0), np.float32(255.0))
    background = np.uint8(optics.background_level)
    windows = np.full((loaded.size, geometry.flat_index.shape[1]), background, np.uint8)
    windows[:, :k] = np.where(index < optics.image_size_px ** 2, lit.astype(np.uint8),
                              background)
    return windows


@pytest.mark.parametrize("case", range(len(CASES)))
def test_render_windows_is_spot_intensity_per_pixel(case):
    """Element-wise float32 arithmetic (no sums): the grey values agree exactly."""
    layout, optics = CASES[case]
    geometry = camera_geometry(layout, optics)
    size = optics.image_size_px
    rng = np.random.default_rng(case)
    for _ in range(20):
        loads = random_loads(rng, layout.n_elements)
        loaded = np.flatnonzero(loads[:, 2] > 0.0)
        draw, start = NO_DRAWS, 0
        if optics.read_noise_sigma > 0.0:
            start = int(rng.integers(0, geometry.flat_index[loaded].min() + 1))
            draw = read_noise_draws(rng, size * size + 1)[start:]
        windows, _ = render_windows(layout, optics, loads, loaded, draw, start)
        np.testing.assert_array_equal(
            windows, reference_windows(layout, optics, loads, loaded, draw, start))


def test_pairwise_sum_is_within_its_rounding_bound():
    rng = np.random.default_rng(0)
    for n in [0, 1, 7, 8, 9, 127, 128, 129, 136, 255, 256, 257, 1000, 4099]:
        a = rng.standard_normal(n) * 10.0 ** rng.uniform(-8, 8, n)
        for x, eps in ((a, EPS), (a.astype(np.float32), EPS32)):
            exact = math.fsum(x.astype(float))
            # 16 terms per accumulator, then the 8 and the halving tree.
            bound = (19 + math.log2(max(n, 1))) * eps * np.abs(x).astype(float).sum()
            assert abs(float(pairwise_sum(x, n)) - exact) <= bound
            assert abs(float(pairwise_sum(x, n)) - float(x.sum())) <= 2 * bound
            # A zero tail is skipped unread, to the bit.
            padded = np.concatenate([np.abs(x), np.zeros(300, x.dtype)])
            assert pairwise_sum(padded, n) == pairwise_sum(padded, padded.size)


def reference_moments(windows, rows, layout, optics, previous):
    """Eqs. (5)-(9) in float64 (the kernel sums in float32); rows: all when None."""
    geometry = camera_geometry(layout, optics)
    n = layout.n_elements
    rows = np.arange(n) if rows is None else rows
    dg = increment_table(optics)[windows].astype(float)
    grey = dg.sum(axis=1)
    G = np.zeros(n)
    G[rows] = grey * geometry.element_pixel_area_mm2[rows]
    centroid = np.full((n, 2), np.nan)
    with np.errstate(invalid="ignore", divide="ignore"):
        centroid[rows] = np.einsum("lk,clk->lc", dg,
                                   geometry.e_mm[:, rows].astype(float)) / grey[:, None]
    displacement = np.zeros((n, 2)) if previous is None else centroid - previous
    return G, centroid, np.nan_to_num(displacement, nan=0.0)


def assert_moments(result, windows, rows, layout, optics, previous):
    G, centroid, displacement = reference_moments(windows, rows, layout, optics, previous)
    # float32 sums of at most K terms: within K eps32 (relative, and of the window's
    # extent for the centroid).
    K = windows.shape[1]
    extent = np.abs(camera_geometry(layout, optics).e_mm).max()
    tie = np.abs(G - optics.detection_threshold) <= K * EPS32 * G
    detected = G >= optics.detection_threshold
    assert np.array_equal(result["detected"][~tie], detected[~tie])
    seen = result["detected"] & detected
    np.testing.assert_allclose(result["G"][seen], G[seen], rtol=K * EPS32)
    assert not result["G"][~result["detected"]].any()
    assert np.isnan(result["centroid_mm"][~result["detected"]]).all()
    np.testing.assert_allclose(result["centroid_mm"][seen], centroid[seen], rtol=0,
                               atol=2 * K * EPS32 * extent)
    both = result["detected"] & (False if previous is None else ~np.isnan(previous[:, 0]))
    np.testing.assert_allclose(result["displacement_mm"][both & detected],
                               displacement[both & detected], rtol=0,
                               atol=2 * K * EPS32 * extent)
    assert not result["displacement_mm"][~both].any()


@pytest.mark.parametrize("case", range(len(CASES)))
def test_window_moments_are_the_float64_moments(case):
    """On whole images (every window, noise included) and on the loaded windows."""
    layout, optics = CASES[case]
    geometry = camera_geometry(layout, optics)
    rng = np.random.default_rng(10 + case)
    previous, spots = None, 0
    for _ in range(8):
        loads = random_loads(rng, layout.n_elements)
        image = render_image(layout, optics, loads, rng)
        windows = np.take(np.append(image.ravel(), np.uint8(optics.background_level)),
                          geometry.flat_index)
        result = process_image(image, layout, optics, previous)
        assert_moments(result, windows, None, layout, optics, previous)
        loaded = np.flatnonzero(loads[:, 2] > 0.0)
        result = process_windows(windows[loaded], loaded, layout, optics, previous)
        assert_moments(result, windows[loaded], loaded, layout, optics, previous)
        previous = result["centroid_mm"]
        spots += result["detected"].sum()
    assert spots > 8 * 0.1 * layout.n_elements  # the loads light spots


@pytest.mark.parametrize("which", ["default", "dense"])
def test_calibrated_forces_are_normal_and_shear_force(which):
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
        expected = np.column_stack([calibration.shear_force(centroid),
                                    calibration.normal_force(G)])
        expected[G == 0.0] = 0.0
        np.testing.assert_allclose(calibration.forces(G, centroid), expected,
                                   rtol=1e-12, atol=4 * EPS)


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


def reference_element_loads(layout, p_SQ, pressure, area, n_S, f_S, m_S_So):
    """element_loads' model (its module docstring) in numpy."""
    pA = pressure * area
    total = pA.sum()
    owner = layout.assign_to_elements(p_SQ)
    sensed = owner >= 0
    f_pressure = -pA[:, None] * np.where(sensed[:, None], layout.z_SE[owner], n_S)
    c = (pA[:, None] * p_SQ).sum(axis=0) / total
    n_bar = (pA[:, None] * n_S).sum(axis=0)
    n_bar /= np.linalg.norm(n_bar)
    r = p_SQ - c
    a = (f_S - f_pressure.sum(axis=0)) / total
    torsion = n_bar @ (m_S_So - np.cross(c, f_S) - np.cross(r, f_pressure).sum(axis=0))
    r_perp = r - np.outer(r @ n_bar, n_bar)
    polar_moment = pA @ (r_perp * r_perp).sum(axis=1)
    k = torsion / polar_moment if polar_moment > 0.0 else 0.0
    f_SQ = f_pressure + pA[:, None] * (a + k * np.cross(n_bar, r))
    f_S_elements = np.zeros((layout.n_elements, 3))
    np.add.at(f_S_elements, owner[sensed], f_SQ[sensed])
    loads_E = np.einsum("nji,nj->ni", layout.R_S_E, f_S_elements)
    loads_E[:, 2] *= -1.0
    return {"loads_E": loads_E, "f_S_elements": f_S_elements,
            "f_S_unsensed": f_SQ[~sensed].sum(axis=0), "element_of_sample": owner,
            "torsion_Nm": k * polar_moment}


@pytest.mark.parametrize("layout", [DomeLayout(), dense_layout(164)])
def test_element_loads_are_the_numpy_model(layout):
    rng = np.random.default_rng(3)
    for m in [1, 2, 9, 130, 320, 777]:
        patch = random_patch(rng, m)
        result = element_loads(layout, *patch)
        reference = reference_element_loads(layout, *patch)
        assert result.keys() == reference.keys()
        np.testing.assert_array_equal(result["element_of_sample"],
                                      reference["element_of_sample"])
        # Forces: the summation bound of the patch's scale, sum(pA) + |f_S| [N];
        # the torsion that of its moments about So (radius 10 mm).
        force = patch[1] @ patch[2] + np.linalg.norm(patch[4])
        for key, scale in (("loads_E", force), ("f_S_elements", force),
                           ("f_S_unsensed", force),
                           ("torsion_Nm", 0.01 * force + np.linalg.norm(patch[5]))):
            np.testing.assert_allclose(result[key], reference[key], rtol=1e-12,
                                       atol=m * EPS * scale, err_msg=key)


@pytest.mark.parametrize("layout", [DomeLayout(), dense_layout(164)])
def test_nearest_elements_is_assign_to_elements_or_defers(layout):
    """Owners exact: where the nearest element leads by over kernels.contact._DOT_LEAD any
    rounding of the dots picks it; otherwise the kernel defers to numpy."""
    rng = np.random.default_rng(8)
    p_SQ = random_patch(rng, 2000)[0][4:]  # not So
    owner, settled = nearest_elements(p_SQ, layout.cos_cap, layout.u_SE_T,
                                      layout.cos_clear)
    assert settled
    np.testing.assert_array_equal(owner, layout.assign_to_elements(p_SQ))
    # Midway between two elements (a tie up to rounding), or at So: numpy decides.
    midway = layout.u_SE[1] + layout.u_SE[2]
    for point in (midway, np.zeros(3)):
        assert not nearest_elements(np.vstack([p_SQ[:5], point]), layout.cos_cap,
                                    layout.u_SE_T, layout.cos_clear)[1]


@pytest.mark.parametrize("layout", [DomeLayout(), dense_layout(164)])
def test_nearest_elements_keeps_the_previous_element_only_when_clear(layout):
    """Points marching from each element to its nearest neighbour: where the kernel
    keeps the previous point's element (DomeLayout.cos_clear) it is numpy's, and at
    the midpoint it still defers."""
    u = layout.u_SE
    angle = np.arccos(np.clip(u @ u.T, -1.0, 1.0))
    np.fill_diagonal(angle, np.inf)
    t = np.array([0.0, 0.3, 0.45, 0.499, 0.501, 0.55, 0.7, 1.0])
    for e in range(layout.n_elements):
        f = int(np.argmin(angle[e]))
        w = angle[e, f]  # along the great circle from e to f
        points = (np.sin((1.0 - t) * w)[:, None] * u[e]
                  + np.sin(t * w)[:, None] * u[f]) / np.sin(w)
        owner, settled = nearest_elements(points, layout.cos_cap, layout.u_SE_T,
                                          layout.cos_clear)
        assert settled
        np.testing.assert_array_equal(owner, layout.assign_to_elements(points))
        assert not nearest_elements(np.vstack([u[e], u[e] + u[f]]), layout.cos_cap,
                                    layout.u_SE_T, layout.cos_clear)[1]


class FakeField:
    def __init__(self, values):
        self.EvaluateAtVertex = lambda v: float(values[v])


class FakeMesh:
    def __init__(self, vertices, face_data):
        self._vertices, self._face_data = vertices, face_data
        # As a triangle mesh: every face's first three vertices.
        self.triangles, i = [], 0
        while i < len(face_data):
            self.triangles.append(face_data[i + 1:i + 4])
            i += face_data[i] + 1

    def num_elements(self):
        return len(self.triangles)

    def element(self, f):
        return type("Triangle", (), {"vertex": lambda _, k: self.triangles[f][k]})()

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

    def centroid(self):
        return self.centre

    def F_Ac_W(self):
        wrench = type("Wrench", (), {})()
        wrench.get_coeffs = lambda: np.concatenate([self.wrench[1], self.wrench[0]])
        return wrench


def reference_samples(contact, sign, bary):
    """A contact's samples in numpy: each (fan) triangle's barycentric grid, its
    area shared equally, the face normal (into M) out of the dome when it is N."""
    table = _vertex_table(contact.mesh, contact.field)
    if contact.triangles:
        A, B, C = (table[list(t)] for t in zip(*contact.mesh.triangles))
    else:
        A, B, C = fan_triangles(contact.mesh.face_data(), table)
    n = np.cross(B[:, :3] - A[:, :3], C[:, :3] - A[:, :3])
    area = 0.5 * np.linalg.norm(n, axis=1)
    keep = area > 0.0
    corners = np.stack([A, B, C], axis=1)[keep]  # (T, 3, 4)
    samples = np.einsum("qc,tcj->tqj", bary, corners).reshape(-1, 4)
    k = len(bary)
    n_W = np.repeat(-sign * n[keep] / (2.0 * area[keep, None]), k, axis=0)
    return samples[:, :3], samples[:, 3], np.repeat(area[keep] / k, k), n_W


def test_sample_contacts_are_the_numpy_samples():
    rng = np.random.default_rng(5)
    for n_faces, level, triangles in [(1, 1, False), (5, 2, False), (24, 2, False),
                                      (60, 3, False), (24, 2, True)]:
        contacts = [(fake, fake, sign) for fake, sign in
                    [(FakeContact(rng, n_faces, triangles), 1.0),
                     (FakeContact(rng, 3, triangles), -1.0)]]
        X_WS = RigidTransform(RollPitchYaw(0.3, -0.2, 0.5), [0.01, -0.02, 0.03])
        samples = sample_contacts(contacts, X_WS, level)
        assert samples.num_faces == sum(len(fake.mesh.triangles) for fake, _, _ in contacts)
        p, pressure, area, n_W = (np.concatenate(x) for x in zip(*[
            reference_samples(fake, sign, _barycentric_grid(level))
            for fake, _, sign in contacts]))
        R_SW, p_WS = X_WS.rotation().inverse().matrix(), X_WS.translation()
        field = max(np.abs(fake.field.EvaluateAtVertex(v)) for fake, _, _ in contacts
                    for v in range(fake.mesh.num_vertices()))
        # Three-term sums of corners within 10 mm (the samples), then of offsets
        # within 50 mm (to S): a few ulps of those.
        np.testing.assert_allclose(samples.p_SQ, (p - p_WS) @ R_SW.T, rtol=0,
                                   atol=8 * EPS * 0.05)
        np.testing.assert_allclose(samples.pressure, np.maximum(pressure, 0.0), rtol=0,
                                   atol=4 * EPS * field)
        np.testing.assert_allclose(samples.area, area, rtol=1e-12)
        np.testing.assert_allclose(samples.n_S, n_W @ R_SW.T, rtol=0, atol=1e-12)
        # The plant's wrench on the dome: each contact's, signed, about So, in S.
        f_W = sum(sign * fake.wrench[0] for fake, _, sign in contacts)
        m_W = sum(sign * fake.wrench[1] + np.cross(fake.centre - p_WS, sign * fake.wrench[0])
                  for fake, _, sign in contacts)
        np.testing.assert_allclose(samples.f_S, R_SW @ f_W, rtol=0, atol=1e-14)
        np.testing.assert_allclose(samples.m_S_So, R_SW @ m_W, rtol=0, atol=1e-15)


@pytest.mark.parametrize("noise_seed", [0, 7, 2**32 - 1, 2**32, 2**64 + 3, (0, 0),
                                        (5, 123456), (2**33, 1, 2, 3, 4, 5)])
def test_noise_words_are_numpys_pcg64(noise_seed):
    """Integer arithmetic: the words are numpy's own on any machine."""
    from numpy.random.bit_generator import _coerce_to_uint32_array
    words = entropy_words(noise_seed)
    np.testing.assert_array_equal(words, _coerce_to_uint32_array(noise_seed))
    expected = np.random.default_rng(noise_seed).bit_generator.random_raw(70000)
    fine, coarse = pcg64_jumps(16, 1), pcg64_jumps(70000 // 16 + 1, 16)
    # Runs in any order, overlapping, at jump boundaries and between them.
    runs = np.array([(3, 40), (0, 1), (16, 17), (255, 300), (20, 25), (69990, 70000),
                     (40000, 40007)])
    got, first = noise_words(words, runs, fine, coarse)
    assert first == 0 and got.size == 70000
    for w0, w1 in runs:
        np.testing.assert_array_equal(got[w0:w1], expected[w0:w1])
    with pytest.raises(ValueError, match="non-negative"):
        entropy_words((3, -1))
    with pytest.raises(TypeError):
        entropy_words((3, 1.5))


def test_window_word_runs_cover_each_windows_draws():
    """read_noise_draws packs four draws in a word: every window pixel's word is in
    one of its element's runs, one run per row, each no longer than its row's
    pixels' words."""
    layout, optics = CASES[3]
    geometry = camera_geometry(layout, optics)
    runs, run_start = window_word_runs(optics, geometry)
    size = optics.image_size_px
    for e, index in enumerate(geometry.flat_index):
        index = index[index < size * size]
        mine = runs[run_start[e]:run_start[e + 1]]
        assert len(mine) == np.unique(index // size).size
        word = index // 4
        assert np.all(((word[:, None] >= mine[:, 0]) & (word[:, None] < mine[:, 1])
                       ).sum(axis=1) >= 1)
        assert (mine[:, 1] - mine[:, 0]).sum() <= index.size // 4 + 2 * len(mine)


def test_an_unwritable_cache_compiles_without_one(monkeypatch):
    """No writable cache location: a warning, and the kernels still compile."""
    def no_locator(**options):
        raise RuntimeError("cannot cache function '_probe': no locator available for "
                           "file '__init__.py'")

    monkeypatch.setattr(kernels, "njit", no_locator)
    with pytest.warns(RuntimeWarning, match="NUMBA_CACHE_DIR"):
        assert not kernels._cache_available()

    def other_error(**options):
        raise RuntimeError("something else")

    monkeypatch.setattr(kernels, "njit", other_error)
    with pytest.raises(RuntimeError, match="something else"):
        kernels._cache_available()
    monkeypatch.undo()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert kernels._cache_available()
