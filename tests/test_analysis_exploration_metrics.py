"""The exploration's metrics on synthetic finger positions and forces: the contour, the
force band, and keeping touch through the concave parts."""

import numpy as np
import pytest

from tactile_drake.arm import geometry as geo
from tactile_drake.analysis.exploration_metrics import (
    concave_metrics, concave_peak_windows, contact_side_angle_deg, contour_errors,
    in_contact, intervals, profile_segments, reconstruct_contour, representative_element,
    share_in_band, stop_engaged)
from tactile_drake.control.exploration import ExplorationFlag
from tactile_drake.sensor.config import SensorConfig
from tactile_drake.experiments.sinusoid_profile import SinusoidProfile

R = geo.DOME_RADIUS


def test_reconstruct_contour_and_errors():
    profile = SinusoidProfile()
    s = np.linspace(0.0, profile.period, 50)
    half = profile.half_width(s)
    offset = 0.002  # object centre at x_FG = +2 mm; widths are offset-free
    surfaces = reconstruct_contour(offset + half + R, offset - half - R, R)
    np.testing.assert_allclose(surfaces, [offset + half, half - offset])
    width = surfaces.sum(axis=0)
    width[10] += 0.0003
    mask = np.zeros(50, bool)
    mask[5:20] = True
    errors = contour_errors(s, width, profile, mask)
    assert errors["max_mm"] == pytest.approx(0.3)
    assert errors["rms_mm"] == pytest.approx(0.3 / np.sqrt(15))
    assert errors["explored_length_mm"] == pytest.approx(1e3 * (s[19] - s[5]))
    with pytest.raises(ValueError, match="no samples"):
        contour_errors(s, width, profile, np.zeros(50, bool))


def test_share_in_band():
    assert share_in_band([0.05, 0.08, 0.1, 0.2, 0.21], 0.08, 0.2) == pytest.approx(0.4)
    with pytest.raises(ValueError):
        share_in_band([], 0.08, 0.2)


def test_in_contact_and_stop_engaged():
    F = np.array([[0.0, 0.004], [0.0, 0.006], [0.1, 0.0]])
    np.testing.assert_array_equal(in_contact(F), [False, True, True])
    # Dome centres 15 mm out: a 10 mm surface gap at the stop; the flag must be CLOSE.
    x = np.array([[0.015, -0.015], [0.015, -0.015], [0.016, -0.015], [0.015, -0.015]])
    close, hold = int(ExplorationFlag.CLOSE), int(ExplorationFlag.HOLD)
    flags = np.array([[close, hold], [hold, hold], [close, close], [hold, close]])
    np.testing.assert_array_equal(stop_engaged(x, flags, R, 0.010),
                                  [True, False, False, True])


def test_intervals():
    t = np.array([0.0, 0.1, 0.2, 0.3, 0.4, 0.5])
    assert intervals(t, [True, True, False, False, True, True]) == [[0.0, 0.1], [0.4, 0.5]]
    assert intervals(t, [False, False, True, False, False, False]) == [[0.2, 0.2]]
    assert intervals(t, np.zeros(6, bool)) == []


def test_profile_segments():
    profile = SinusoidProfile(length=0.2, periods=2)  # period 100 mm: concave at 50, 150
    segments = profile_segments(profile, 0.01, 0.16)
    assert [k for k, _, _ in segments] == ["narrowing", "widening", "narrowing", "widening"]
    np.testing.assert_allclose([(a, b) for _, a, b in segments],
                               [(0.01, 0.05), (0.05, 0.10), (0.10, 0.15), (0.15, 0.16)])
    assert [k for k, _, _ in profile_segments(profile, 0.06, 0.09)] == ["widening"]
    assert profile_segments(profile, 0.1, 0.1) == []


def test_representative_element():
    F = np.array([[0.05, 0.02, 0.01],
                  [0.05, 0.06, 0.01],
                  [0.04, 0.01, 0.03],
                  [0.001, 0.002, 0.0]])  # no contact: not counted
    assert representative_element(F) == (0, pytest.approx(2 / 3))
    assert representative_element(F, candidates=[1, 2]) == (1, pytest.approx(2 / 3))
    assert representative_element(np.zeros((2, 3))) == (None, 0.0)


def test_contact_side_angle_deg():
    theta = np.radians([0.0, 20.0, 20.0, 20.0])
    phi = np.radians([0.0, 0.0, 90.0, 180.0])
    F = np.array([[0.1, 0.0, 0.0, 0.0],    # on the pole
                  [0.0, 0.1, 0.0, 0.0],    # on the +x_S element: its 20 deg
                  [0.1, 0.1, 0.05, 0.1],   # +x_S and -x_S cancel; y_S is not counted
                  [0.06, 0.0, 0.0, 0.02],  # toward -x_S
                  [0.0, 0.0, 0.0, 0.0]])
    angles = contact_side_angle_deg(F, theta, phi)
    np.testing.assert_allclose(angles[:4], [0.0, 20.0, 0.0,
                                            -np.degrees(np.arcsin(np.sin(np.radians(20)) / 4))],
                               atol=1e-12)
    assert np.isnan(angles[4])


def test_concave_peak_windows():
    s = np.linspace(0.0, 0.2, 9)  # every 25 mm; peak at 100 mm, period 80 mm
    w = concave_peak_windows(s, 0.1, 0.08)
    np.testing.assert_allclose(s[w["before"]], [0.075])
    np.testing.assert_allclose(s[w["at"]], [0.1])
    np.testing.assert_allclose(s[w["after"]], [0.125])


def _layout():
    return SensorConfig(ring_polar_deg=[0.0, 20.0], ring_counts=[1, 2]).make_layout()


def test_concave_metrics_on_a_contact_that_changes_side():
    """One period from convex to convex: the pole element always largest, the contact
    on the +x_S first-ring element (phi 0) while narrowing and on the -x_S one (phi 180
    deg) while widening, the force 0.10 N at the concave peak and 0.05 N elsewhere."""
    layout = _layout()
    profile = SinusoidProfile(length=0.2, periods=2)  # period 100 mm, concave at 50 mm
    s = np.linspace(0.0, 0.1, 101)
    pole = np.where(np.abs(s - 0.05) <= 0.0125, 0.10, 0.05)
    side = 0.02
    F = np.zeros((101, 3))
    F[:, 0] = pole
    F[s < 0.05, 1] = side
    F[s >= 0.05, 2] = side
    element_forces = np.stack([F, F[:, [0, 2, 1]]])  # finger 2 mirrored
    m = concave_metrics(s, element_forces, element_forces.sum(axis=2), layout, profile)
    assert [seg["kind"] for seg in m["segments"]] == ["narrowing", "widening"]
    assert m["segments"][0]["representative_element"] == [0, 0]
    assert m["segments"][0]["ring1_representative_element"] == [1, 2]
    assert m["segments"][1]["ring1_representative_element"] == [2, 1]
    assert m["representative_element_changes_at_concave"] == [[False, False]]
    assert m["ring1_representative_element_changes_at_concave"] == [[True, True]]
    assert m["contact_side_flips_at_concave"] == [[True, True]]
    (peak,) = m["concave_peaks"]
    assert peak["s_mm"] == 50.0
    assert peak["element_force_max_N"] == {"before": [0.05, 0.05], "at": [0.1, 0.1],
                                           "after": [0.05, 0.05]}
    assert peak["total_force_mean_N"]["before"] == [0.07, 0.07]
    assert m["concave_peak_force_higher_than_before"] == [[True, True]]
    # Lower at the peak than before: not higher.
    element_forces[:, np.abs(s - 0.05) <= 0.0125, 0] = 0.01
    m = concave_metrics(s, element_forces, element_forces.sum(axis=2), layout, profile)
    assert m["concave_peak_force_higher_than_before"] == [[False, False]]
