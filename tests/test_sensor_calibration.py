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
from tactile_drake.sensor.measurement import measure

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
        measured = measure(LAYOUT, OPTICS, calibration, true, None, rng)["forces_E"]
        np.testing.assert_allclose(measured[:, 2], force, rtol=0.03)
        assert np.all(np.abs(measured[:, :2]) < 0.03)


@pytest.mark.parametrize("axis", [0, 1])
def test_shear_round_trip_within_3_percent(calibration, axis):
    """10-sample mean, 0.2 <= |F_t| <= 1 N, at the calibration normal load."""
    rng = np.random.default_rng(12 + axis)
    for force in (-1.0, -0.55, -0.2, 0.2, 0.37, 0.8, CALIBRATED_SHEAR_N):
        true = np.zeros((41, 3))
        true[:, 2] = SHEAR_CALIBRATION_NORMAL_N
        true[:, axis] = force
        samples = [measure(LAYOUT, OPTICS, calibration, true, None, rng)["forces_E"]
                   for _ in range(10)]
        np.testing.assert_allclose(np.mean(samples, axis=0)[:, axis], force, rtol=0.03)


def test_no_contact_reads_zero(calibration):
    rng = np.random.default_rng(2)
    previous = None
    for _ in range(20):
        out = measure(LAYOUT, OPTICS, calibration, np.zeros((41, 3)), previous, rng)
        previous = out["centroid_mm"]
        assert not out["forces_E"].any() and not out["displacement_mm"].any()
        assert not out["G"].any()


def test_no_contact_noiseless_image_is_background():
    optics = dataclasses.replace(OPTICS, read_noise_sigma=0.0)
    calibration = run_calibration(optics, n_frames=1, n_normal=4, n_shear=2)
    out = measure(LAYOUT, optics, calibration, np.zeros((41, 3)), None, None)
    assert np.all(out["image"] == optics.background_level)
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
