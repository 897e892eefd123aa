"""CCD rendering and image processing (eqs. 5-9)."""

import dataclasses

import numpy as np
import pytest

from tactile_drake.sensor.camera import OpticsParams, camera_geometry
from tactile_drake.sensor.dome import DomeLayout, dense_layout
from tactile_drake.sensor.image_processing import process_image
from tactile_drake.sensor.optics import (contact_brightness, render_image,
                                         shear_displacement_mm, spot_radius_mm)

LAYOUT = DomeLayout()
OPTICS = OpticsParams()
NOISELESS = dataclasses.replace(OPTICS, read_noise_sigma=0.0)


def loads(normal=0.0, shear_x=0.0, shear_y=0.0, which=slice(None)):
    out = np.zeros((LAYOUT.n_elements, 3))
    out[which] = (shear_x, shear_y, normal)
    return out


def test_no_load_without_noise_is_exactly_background():
    image = render_image(LAYOUT, NOISELESS, loads())
    assert image.dtype == np.uint8 and image.shape == (200, 200)
    assert np.all(image == OPTICS.background_level)
    result = process_image(image, LAYOUT, NOISELESS)
    assert not result["G"].any() and not result["detected"].any()
    assert np.all(np.isnan(result["centroid_mm"]))


def test_no_load_with_noise_detects_nothing():
    rng = np.random.default_rng(1)
    for _ in range(50):
        image = render_image(LAYOUT, OPTICS, loads(), rng)
        assert not process_image(image, LAYOUT, OPTICS)["detected"].any()
    assert image.std() > 0.3  # the noise is there


def test_noise_is_seeded():
    a = render_image(LAYOUT, OPTICS, loads(1.0), np.random.default_rng(7))
    b = render_image(LAYOUT, OPTICS, loads(1.0), np.random.default_rng(7))
    np.testing.assert_array_equal(a, b)


def test_spot_appears_at_the_loaded_element_only():
    image = render_image(LAYOUT, NOISELESS, loads(1.0, which=12))
    result = process_image(image, LAYOUT, NOISELESS)
    assert np.flatnonzero(result["detected"]).tolist() == [12]
    lit = image.astype(float) - OPTICS.background_level
    row, col = np.indices(image.shape)
    centre = np.array([(lit * col).sum(), (lit * row).sum()]) / lit.sum()
    x, y = (centre + 0.5) * NOISELESS.pixel_mm - 0.5 * NOISELESS.fov_mm
    np.testing.assert_allclose([x, y], 1e3 * LAYOUT.p_SE[12, :2], atol=NOISELESS.pixel_mm)


def test_G_grows_and_saturates_with_normal_load():
    forces = np.array([0.05, 0.2, 0.5, 1.0, 2.0, 4.0])
    G = np.array([process_image(render_image(LAYOUT, NOISELESS, loads(f)), LAYOUT,
                                NOISELESS)["G"] for f in forces])
    assert np.all(np.diff(G, axis=0) > 0.0)
    gain = np.diff(G, axis=0) / np.diff(forces)[:, None]
    assert np.all(np.diff(gain, axis=0) < 0.0)  # saturating (concave)
    # G is defined on the dome surface: elements on every ring agree.
    assert np.ptp(G[3]) / G[3].mean() < 0.02


def test_laws_are_monotone_and_saturating():
    assert spot_radius_mm(0.0, OPTICS) == 0.0 and contact_brightness(0.0, OPTICS) == 0.0
    # The lightest touch lights the tip caps' area, dimly; full contact within ~5 mN.
    assert spot_radius_mm(1e-6, OPTICS) == pytest.approx(OPTICS.spot_tip_radius_mm, rel=1e-4)
    assert contact_brightness(1e-6, OPTICS) < 0.01 * OPTICS.spot_brightness
    assert contact_brightness(0.005, OPTICS) > 0.99 * OPTICS.spot_brightness
    assert spot_radius_mm(1e4, OPTICS) == pytest.approx(OPTICS.spot_radius_max_mm, rel=1e-4)
    F = np.geomspace(1e-5, 10.0, 60)
    assert np.all(np.diff(spot_radius_mm(F, OPTICS)) > 0)
    assert np.all(np.diff(contact_brightness(F, OPTICS)) >= 0)
    u = shear_displacement_mm(np.linspace(-3, 3, 61), OPTICS)
    assert np.all(np.diff(u) > 0) and np.max(np.abs(u)) < OPTICS.shear_u_max_mm
    slope = np.diff(u[30:])
    assert np.all(np.diff(slope) < 0)  # stiffening: less displacement per newton


@pytest.mark.parametrize("element", [0, 3, 12, 30])
def test_centroid_is_the_shear_displacement_in_the_element_frame(element):
    shear = (0.4, -0.25)
    image = render_image(LAYOUT, NOISELESS, loads(1.0, *shear, which=element))
    centroid = process_image(image, LAYOUT, NOISELESS)["centroid_mm"][element]
    np.testing.assert_allclose(centroid, shear_displacement_mm(shear, OPTICS), atol=0.003)


def test_displacement_is_the_centroid_difference_and_zero_when_the_spot_appears():
    first = process_image(render_image(LAYOUT, NOISELESS, loads(1.0, 0.2, which=5)),
                          LAYOUT, NOISELESS, None)
    # Spot appears on element 5: no previous centroid, so 0 (not a jump from 0).
    assert not first["displacement_mm"].any()
    previous = process_image(render_image(LAYOUT, NOISELESS, loads()), LAYOUT, NOISELESS)
    appear = process_image(render_image(LAYOUT, NOISELESS, loads(1.0, 0.2, which=5)),
                           LAYOUT, NOISELESS, previous["centroid_mm"])
    assert not appear["displacement_mm"].any()
    moved = process_image(render_image(LAYOUT, NOISELESS, loads(1.0, 0.3, which=5)),
                          LAYOUT, NOISELESS, appear["centroid_mm"])
    np.testing.assert_allclose(moved["displacement_mm"][5],
                               moved["centroid_mm"][5] - appear["centroid_mm"][5])
    assert moved["displacement_mm"][5, 0] > 0.01
    gone = process_image(render_image(LAYOUT, NOISELESS, loads()), LAYOUT, NOISELESS,
                         moved["centroid_mm"])
    assert not gone["displacement_mm"].any()


def test_G_is_continuous_at_touch_down_and_the_lightest_loads_are_not_detected():
    forces = np.array([1e-5, 1e-4, 3e-4, 5e-4])
    G = np.array([process_image(render_image(LAYOUT, NOISELESS, loads(f)), LAYOUT,
                                dataclasses.replace(NOISELESS, detection_threshold=1e-9)
                                )["G"] for f in forces])
    assert np.all(np.diff(G, axis=0) > 0.0) and G[0].max() < 1.0  # no jump at 0+
    assert np.all(G[-1] < OPTICS.detection_threshold)
    rng = np.random.default_rng(4)
    for _ in range(20):
        result = process_image(render_image(LAYOUT, OPTICS, loads(5e-4), rng), LAYOUT, OPTICS)
        assert not result["detected"].any()


# Goal of the spot model: from the detection limit (~0.7 mN; 0.6-0.8 mN flickers)
# to 2 N, every detected element's centroid is precise enough that constant load
# never looks like a 4 um slip, in one image per sample.
NOISE_FLOOR_LOADS = [6e-4, 7e-4, 8e-4, 1e-3, 2e-3, 5e-3, 0.02, 0.1, 0.5, 2.0]


@pytest.mark.parametrize("normal", NOISE_FLOOR_LOADS)
def test_noise_floor_of_every_detected_element_at_constant_load(normal):
    rng = np.random.default_rng(int(normal * 1e4) + 17)
    steady = loads(normal)
    steady[:, :2] = rng.uniform(-0.3, 0.3, (LAYOUT.n_elements, 2))  # any constant shear
    previous, displacements, both = None, [], []
    for _ in range(201):
        result = process_image(render_image(LAYOUT, OPTICS, steady, rng), LAYOUT, OPTICS,
                               previous)
        if previous is not None:
            both.append(result["detected"] & ~np.isnan(previous[:, 0]))
            displacements.append(result["displacement_mm"])
        previous = result["centroid_mm"]
    d, both = np.array(displacements), np.array(both)
    if normal >= 8e-4:
        assert both.all()
    if normal <= 6e-4:
        assert both.mean() < 0.5  # the limit itself: flickers
    assert not d[~both].any()  # no spot on either sample: no displacement
    for i in np.flatnonzero(both.sum(axis=0) >= 20):
        assert np.all(np.std(d[both[:, i], i], axis=0) <= 0.001)
    assert np.max(np.hypot(d[..., 0], d[..., 1])) < 0.004


@pytest.mark.parametrize("normal", [2e-3, 0.01, 0.05, 0.3, 1.0, 2.0])
def test_a_6_um_shear_step_is_seen_on_the_next_sample(normal):
    """Holds from 2 mN to 2 N (below 2 mN the dimmer spot leaves < 4 sigma margin)."""
    rng = np.random.default_rng(int(normal * 1e3) + 5)
    for trial in range(6):
        axis = trial % 2
        u = rng.uniform(-0.06, 0.06, (LAYOUT.n_elements, 2))
        before = loads(normal)
        before[:, :2] = OPTICS.shear_force_scale_N * np.arctanh(u / OPTICS.shear_u_max_mm)
        u[:, axis] += 0.006
        after = loads(normal)
        after[:, :2] = OPTICS.shear_force_scale_N * np.arctanh(u / OPTICS.shear_u_max_mm)
        previous = process_image(render_image(LAYOUT, OPTICS, before, rng), LAYOUT,
                                 OPTICS)["centroid_mm"]
        result = process_image(render_image(LAYOUT, OPTICS, after, rng), LAYOUT, OPTICS,
                               previous)
        assert np.all(result["displacement_mm"][:, axis] > 0.004)


def test_constant_load_noise_floor_and_small_step_detection():
    rng = np.random.default_rng(3)
    steady = loads(1.0, 0.3)
    previous, displacements = None, []
    for _ in range(201):
        result = process_image(render_image(LAYOUT, OPTICS, steady, rng), LAYOUT, OPTICS,
                               previous)
        previous = result["centroid_mm"]
        displacements.append(result["displacement_mm"])
    assert np.all(np.std(displacements[1:], axis=0) <= 0.001)
    # A shear step moving every spot 0.006 mm along x_E is seen on the next sample.
    u = shear_displacement_mm(0.3, OPTICS) + 0.006
    step = loads(1.0, OPTICS.shear_force_scale_N * np.arctanh(u / OPTICS.shear_u_max_mm))
    result = process_image(render_image(LAYOUT, OPTICS, step, rng), LAYOUT, OPTICS, previous)
    assert np.all(np.abs(result["displacement_mm"][:, 0]) > 0.004)


def test_overlapping_windows_are_rejected():
    with pytest.raises(ValueError, match="windows overlap"):
        camera_geometry(dense_layout(164), OPTICS)


def test_bad_optics_are_rejected():
    with pytest.raises(ValueError, match="read_noise_sigma"):
        OpticsParams(read_noise_sigma=-1.0)
    with pytest.raises(ValueError, match="background_level"):
        OpticsParams(background_level=100, spot_brightness=200.0)
    with pytest.raises(ValueError, match="spot_tip_radius_mm"):
        OpticsParams(spot_tip_radius_mm=0.6, spot_radius_max_mm=0.5)
