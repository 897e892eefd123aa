"""The exploration's contour metrics on synthetic finger positions and forces."""

import numpy as np
import pytest

from tactile_drake import arm_geometry as geo
from tactile_drake.analysis.exploration_metrics import (contour_errors,
                                                       reconstruct_contour, share_in_band)
from tactile_drake.sinusoid_profile import SinusoidProfile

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
