"""Dome layout geometry, eq. (3), validation and cell assignment."""

import numpy as np
import pytest

from tactile_drake.sensor.dome import DomeLayout, dense_layout, displacement_E_to_S


def test_default_layout_has_41_elements_on_the_sphere():
    layout = DomeLayout()
    assert layout.n_elements == 41
    np.testing.assert_allclose(np.linalg.norm(layout.p_SE, axis=1), 0.010)
    np.testing.assert_allclose(np.degrees(layout.theta[[0, 1, 9, 25]]), [0, 20, 40, 60])


def test_R_S_E_axes_meridional_azimuthal_outward():
    layout = DomeLayout()
    R = layout.R_S_E
    np.testing.assert_allclose(np.einsum("nji,njk->nik", R, R), np.broadcast_to(np.eye(3), R.shape),
                               atol=1e-12)
    np.testing.assert_allclose(R[:, :, 2], layout.p_SE / layout.radius_m, atol=1e-12)
    # x_E points toward increasing theta: moving along it raises the polar angle.
    step = layout.p_SE + 1e-6 * R[:, :, 0]
    assert np.all(np.arccos(step[:, 2] / np.linalg.norm(step, axis=1)) > layout.theta)
    np.testing.assert_allclose(R[0], np.eye(3))  # polar element: E = S


def test_displacement_E_to_S_is_eq3_as_printed():
    theta, phi = np.radians(40.0), np.radians(30.0)
    c, s = np.cos, np.sin
    printed = np.array([[c(theta) * c(phi), -s(phi), s(theta) * c(phi)],
                        [c(theta) * s(phi), c(phi), s(theta) * s(phi)],
                        [-s(theta), 0.0, c(theta)]])
    np.testing.assert_allclose(displacement_E_to_S(0.3, -0.2, theta, phi),
                               printed @ [0.3, -0.2, 0.0])
    layout = DomeLayout()
    np.testing.assert_allclose(displacement_E_to_S(1.0, 2.0, layout.theta, layout.phi),
                               layout.R_S_E[:, :, :2] @ [1.0, 2.0], atol=1e-15)


@pytest.mark.parametrize("kwargs, field", [
    (dict(ring_counts=(1, 8, 16, 40)), "overlap"),
    (dict(footprint_diameter_m=0.004), "overlap"),
    (dict(ring_counts=(1, 8, 16)), "ring_counts"),
    (dict(ring_polar_deg=(0.0, 20.0, 40.0, 95.0)), "ring_polar_deg"),
    (dict(radius_m=0.0), "radius_m"),
    (dict(ring_counts=(2, 8, 16, 16)), "overlap"),
])
def test_bad_layouts_raise_naming_the_problem(kwargs, field):
    with pytest.raises(ValueError, match=field):
        DomeLayout(**kwargs)


def test_assign_to_elements_nearest_and_outside_cap():
    layout = DomeLayout()
    # Points just off each element centre belong to that element.
    np.testing.assert_array_equal(layout.assign_to_elements(1.01 * layout.p_SE),
                                  np.arange(41))
    beyond = np.array([np.sin(np.radians(75.0)), 0.0, np.cos(np.radians(75.0))])
    inside = np.array([np.sin(np.radians(68.0)), 0.0, np.cos(np.radians(68.0))])
    assert layout.assign_to_elements([beyond, inside]).tolist() == [-1, 25]
    # The centre So has no direction: outside, also beside points that have one.
    assert layout.assign_to_elements([np.zeros(3), beyond, inside]).tolist() == [-1, -1, 25]


@pytest.mark.parametrize("n", [41, 164, 656])
def test_dense_layouts_have_the_requested_count(n):
    assert dense_layout(n).n_elements == n
