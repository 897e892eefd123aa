"""SensorConfig: the dome radius scales the papers' 10 mm sensor, the pole and the radius
are checked, and a calibration is made for any radius in range."""

import dataclasses

import numpy as np
import pytest

from tactile_drake.sensor.camera import OpticsParams, camera_geometry
from tactile_drake.sensor.config import DOME_RADIUS_RANGE_M, SensorConfig
from tactile_drake.sensor.dome import DomeLayout


def test_the_default_is_the_10_mm_sensor_its_packaged_calibration_was_made_for():
    config = SensorConfig()
    assert config.make_layout() == DomeLayout()
    assert config.make_optics() == OpticsParams()
    config.validate()


def test_a_radius_scales_the_lengths_and_keeps_pixels_and_forces():
    optics = SensorConfig(dome_radius_m=0.015, optics={"fov_mm": 22.0}).make_optics()
    reference = OpticsParams(fov_mm=22.0)
    assert optics.fov_mm == pytest.approx(33.0)
    for name in ("spot_radius_max_mm", "spot_edge_mm", "spot_tip_radius_mm",
                 "shear_u_max_mm"):
        assert getattr(optics, name) == pytest.approx(1.5 * getattr(reference, name))
    assert optics.detection_threshold == pytest.approx(2.25 * reference.detection_threshold)
    for name in ("image_size_px", "background_level", "read_noise_sigma",
                 "spot_brightness", "collapse_force_N", "contact_force_N",
                 "shear_force_scale_N", "pixel_threshold"):
        assert getattr(optics, name) == getattr(reference, name)
    layout = SensorConfig(dome_radius_m=0.0075).make_layout()
    assert layout.radius_m == 0.0075
    assert layout.footprint_diameter_m == pytest.approx(0.0015)
    np.testing.assert_array_equal(layout.theta, DomeLayout().theta)


def test_a_scaled_sensor_sees_its_elements_on_the_same_pixels():
    small, default = SensorConfig(dome_radius_m=0.0075), SensorConfig()
    a = camera_geometry(small.make_layout(), small.make_optics())
    b = camera_geometry(default.make_layout(), default.make_optics())
    # The same pixels in each window (pixels equally far from the rest position may
    # sort in another order), at 0.75 times the distance.
    np.testing.assert_array_equal(np.sort(a.flat_index, axis=1),
                                  np.sort(b.flat_index, axis=1))
    np.testing.assert_array_equal(a.pixels_within, b.pixels_within)
    np.testing.assert_allclose(np.sort(np.hypot(*a.e_mm), axis=1),
                               0.75 * np.sort(np.hypot(*b.e_mm), axis=1), atol=1e-6)


@pytest.mark.parametrize("radius_m", DOME_RADIUS_RANGE_M)
def test_a_calibration_for_any_radius_in_range(radius_m):
    config = SensorConfig(dome_radius_m=radius_m)
    calibration = config.calibrate()
    assert calibration.layout == config.make_layout()
    calibration.check_compatible(config.make_layout(), config.make_optics())
    with pytest.raises(ValueError, match="radius_m is 0.01 there"):
        config.validate()  # the packaged calibration is the 10 mm dome's


@pytest.mark.parametrize("changes, message", [
    ({"dome_radius_m": 0.004}, r"'sensor.dome_radius_m' must be a number within "
                               r"\[0.005, 0.02\] m, got 0.004"),
    ({"dome_radius_m": 0.021}, r"'sensor.dome_radius_m' must be a number within "
                               r"\[0.005, 0.02\] m, got 0.021"),
    ({"pole_direction_G": [0.0, 0.0, 0.0]}, "pole_direction_G must be 3 numbers"),
    ({"pole_direction_G": [0.0, 1.0]}, r"'sensor.pole_direction_G' must be a list of 3 "
                                       r"values \(x_G, y_G, z_G\), got \[0.0, 1.0\]"),
])
def test_bad_radius_or_pole_is_refused(changes, message):
    with pytest.raises(ValueError, match=message):
        dataclasses.replace(SensorConfig(), **changes).validate(check_calibration=False)


def test_the_pole_is_normalised():
    np.testing.assert_allclose(SensorConfig(pole_direction_G=[0, 0, -2]).pole_G(),
                               [0, 0, -1])
