"""Calibration (eq. 2) round trip, file handling and measure()."""

import dataclasses
import json

import numpy as np
import pytest

from tactile_drake.sensor.calibration import (CALIBRATED_SHEAR_N, DEFAULT_PATH,
                                              SHEAR_CALIBRATION_NORMAL_N, Calibration,
                                              load_default_calibration, run_calibration)
from tactile_drake.sensor.camera import OpticsParams
from tactile_drake.sensor.dome import DomeLayout
from tactile_drake.sensor.image_processing import noise_stays_dark, process_image
from tactile_drake.sensor.measurement import measure
from tactile_drake.sensor.optics import render_image

LAYOUT = DomeLayout()
OPTICS = OpticsParams()


@pytest.fixture(scope="module")
def calibration():
    # The packaged file must match the current default optics and layout.
    return load_default_calibration()


def test_normal_force_round_trip_within_3_percent(calibration):
    rng = np.random.default_rng(11)
    for force in rng.uniform(0.05, 2.0, 12).tolist() + [0.05, 2.0]:
        true = np.zeros((41, 3))
        true[:, 2] = force
        measured = measure(LAYOUT, OPTICS, calibration, true, None,
                           rng.integers(2**32))["forces_E"]
        np.testing.assert_allclose(measured[:, 2], force, rtol=0.03)
        assert np.all(np.abs(measured[:, :2]) < 0.03)


@pytest.mark.parametrize("force", np.geomspace(8e-4, 2.0, 16).round(5).tolist())
def test_every_sample_within_3_percent_or_2_mN_from_the_detection_limit(calibration,
                                                                        force):
    """Single samples (no averaging), every element, 20 samples per load."""
    rng = np.random.default_rng(int(force * 1e5))
    true = np.zeros((41, 3))
    true[:, 2] = force
    tolerance = max(0.03 * force, 0.002)
    for _ in range(20):
        out = measure(LAYOUT, OPTICS, calibration, true, None, rng.integers(2**32))
        assert out["detected"].all()
        assert np.max(np.abs(out["forces_E"][:, 2] - force)) <= tolerance


def test_below_the_detection_limit_reads_zero_within_the_absolute_tolerance(calibration):
    rng = np.random.default_rng(3)
    for force in (1e-4, 3e-4, 6e-4):
        true = np.zeros((41, 3))
        true[:, 2] = force
        measured = measure(LAYOUT, OPTICS, calibration, true, None,
                           rng.integers(2**32))["forces_E"][:, 2]
        assert np.all((measured == 0.0) | (np.abs(measured - force) <= 0.002))


def gaussian_patch(centre_polar_deg, centre_azimuth_deg, width_deg, total_N):
    """(41, 3) normal loads of a Gaussian pressure blob on the dome, elements
    carrying less than 5 mN dropped (the spec's per-element range 0.005-0.3 N)."""
    theta, phi = np.radians(centre_polar_deg), np.radians(centre_azimuth_deg)
    centre = np.array([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi),
                       np.cos(theta)])
    u = LAYOUT.p_SE / np.linalg.norm(LAYOUT.p_SE, axis=1, keepdims=True)
    angle = np.arccos(np.clip(u @ centre, -1.0, 1.0))
    weight = np.exp(-0.5 * (angle / np.radians(width_deg)) ** 2)
    loads = np.zeros((41, 3))
    loads[:, 2] = total_N * weight / weight.sum()
    loads[loads[:, 2] < 0.005, 2] = 0.0
    return loads


@pytest.mark.parametrize("centre, azimuth, width, total", [
    (0.0, 0.0, 22.0, 0.6), (10.0, 30.0, 18.0, 1.6), (25.0, 0.0, 16.0, 1.2),
    (40.0, 200.0, 15.0, 0.9), (30.0, 100.0, 19.0, 1.9), (0.0, 0.0, 25.0, 0.3)])
def test_distributed_patch_total_normal_force_within_5_percent(calibration, centre,
                                                              azimuth, width, total):
    rng = np.random.default_rng(int(total * 100 + centre))
    loads = gaussian_patch(centre, azimuth, width, total)
    on = loads[:, 2] > 0.0
    assert 10 <= on.sum() <= 25 and loads[:, 2].max() <= 0.3
    for _ in range(5):
        measured = measure(LAYOUT, OPTICS, calibration, loads, None,
                           rng.integers(2**32))["forces_E"]
        assert measured[:, 2].sum() == pytest.approx(loads[:, 2].sum(), rel=0.05)


@pytest.mark.parametrize("axis", [0, 1])
def test_shear_round_trip_within_3_percent(calibration, axis):
    """10-sample mean, 0.2 <= |F_t| <= 1 N, at the calibration normal load."""
    rng = np.random.default_rng(12 + axis)
    for force in (-1.0, -0.55, -0.2, 0.2, 0.37, 0.8, CALIBRATED_SHEAR_N):
        true = np.zeros((41, 3))
        true[:, 2] = SHEAR_CALIBRATION_NORMAL_N
        true[:, axis] = force
        samples = [measure(LAYOUT, OPTICS, calibration, true, None,
                           rng.integers(2**32))["forces_E"] for _ in range(10)]
        np.testing.assert_allclose(np.mean(samples, axis=0)[:, axis], force, rtol=0.03)


def test_no_contact_reads_zero(calibration):
    rng = np.random.default_rng(2)
    previous = None
    for _ in range(20):
        out = measure(LAYOUT, OPTICS, calibration, np.zeros((41, 3)), previous,
                      rng.integers(2**32))
        previous = out["centroid_mm"]
        assert not out["forces_E"].any() and not out["displacement_mm"].any()
        assert not out["G"].any()


def test_no_contact_noiseless_image_is_background():
    optics = dataclasses.replace(OPTICS, read_noise_sigma=0.0)
    calibration = run_calibration(optics, n_frames=1, n_normal=4, n_shear=2)
    assert np.all(render_image(LAYOUT, optics, np.zeros((41, 3))) == optics.background_level)
    out = measure(LAYOUT, optics, calibration, np.zeros((41, 3)), None, None)
    assert not out["forces_E"].any() and not out["displacement_mm"].any()


def test_save_load_round_trip(tmp_path, calibration):
    path = calibration.save(tmp_path / "cal.json")
    loaded = Calibration.load(path, LAYOUT, OPTICS)
    G = np.linspace(1.0, 120.0, 41)
    np.testing.assert_array_equal(loaded.normal_force(G), calibration.normal_force(G))
    centroid = np.full((41, 2), 0.05)
    np.testing.assert_array_equal(loaded.shear_force(centroid),
                                  calibration.shear_force(centroid))


def test_missing_file_is_a_clear_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="nope.json.*tactile-drake calibrate"):
        Calibration.load(tmp_path / "nope.json")


@pytest.mark.parametrize("text", ["{not json", json.dumps({"format": "other"}),
                                  json.dumps({"format": "tactile_drake sensor calibration",
                                              "version": 1})])
def test_corrupt_file_is_a_clear_error(tmp_path, text):
    path = tmp_path / "bad.json"
    path.write_text(text)
    with pytest.raises(ValueError, match="bad.json is corrupt"):
        Calibration.load(path)


def test_file_for_other_optics_is_rejected(tmp_path, calibration):
    path = calibration.save(tmp_path / "cal.json")
    other = dataclasses.replace(OPTICS, read_noise_sigma=1.0)
    with pytest.raises(ValueError, match="cal.json was made for different optics.*"
                                         "read_noise_sigma"):
        Calibration.load(path, LAYOUT, other)
    with pytest.raises(ValueError, match="different optics"):
        measure(LAYOUT, other, calibration, np.zeros((41, 3)), None, None)


def test_non_monotone_curve_is_rejected(tmp_path, calibration):
    data = calibration.to_dict()
    data["normal"]["G_knots"][3][5] = data["normal"]["G_knots"][3][4]
    path = tmp_path / "flat.json"
    path.write_text(json.dumps(data))
    with pytest.raises(ValueError, match="flat.json is corrupt.*not strictly increasing"):
        Calibration.load(path)


def test_packaged_file_exists():
    assert DEFAULT_PATH.is_file()


def _measure_through_the_image(optics, calibration, loads_E, previous, seed):
    """The reference chain: the whole image rendered, every window processed."""
    image = render_image(LAYOUT, optics, loads_E, np.random.default_rng(seed))
    out = process_image(image, LAYOUT, optics, previous)
    out["forces_E"] = np.column_stack([calibration.shear_force(out["centroid_mm"]),
                                       calibration.normal_force(out["G"])])
    return out


@pytest.mark.parametrize("n_loaded", [0, 1, 9, 41])
def test_measure_from_the_loaded_windows_equals_processing_the_whole_image(calibration,
                                                                          n_loaded):
    """The default read noise never passes the pixel threshold, so measure() renders
    and processes only the loaded windows: the results must be bit-identical."""
    assert noise_stays_dark(OPTICS)
    rng = np.random.default_rng(n_loaded)
    previous = None
    for seed in range(6):
        true = np.zeros((41, 3))
        loaded = rng.permutation(41)[:n_loaded]
        true[loaded] = rng.uniform([-0.3, -0.3, 1e-4], [0.3, 0.3, 2.0], (n_loaded, 3))
        # With nothing loaded no noise is drawn, and no seed is needed.
        fast = measure(LAYOUT, OPTICS, calibration, true, previous,
                       seed if n_loaded else None)
        full = _measure_through_the_image(OPTICS, calibration, true, previous, seed)
        for key in ("G", "detected", "centroid_mm", "displacement_mm", "forces_E"):
            np.testing.assert_array_equal(fast[key], full[key], err_msg=key)
        previous = fast["centroid_mm"]


def test_noise_that_can_pass_the_threshold_processes_the_whole_image():
    loud = dataclasses.replace(OPTICS, read_noise_sigma=2.0)
    assert not noise_stays_dark(loud)
    calibration = run_calibration(loud, n_frames=1, n_normal=4, n_shear=2)
    true = np.zeros((41, 3))
    true[3] = (0.1, 0.0, 0.5)
    fast = measure(LAYOUT, loud, calibration, true, None, 1)
    full = _measure_through_the_image(loud, calibration, true, None, 1)
    for key in ("G", "centroid_mm", "forces_E"):
        np.testing.assert_array_equal(fast[key], full[key], err_msg=key)
    # Noise reaches unloaded windows, whose G is read (and is below detection).
    assert fast["detected"][3] and fast["detected"].sum() == 1
