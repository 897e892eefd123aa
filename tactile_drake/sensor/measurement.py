"""One sensor sample: true element loads -> CCD image -> measured element forces."""

from __future__ import annotations

import numpy as np

from tactile_drake.sensor.calibration import Calibration
from tactile_drake.sensor.camera import OpticsParams, camera_geometry
from tactile_drake.sensor.dome import DomeLayout
from tactile_drake.sensor.image_processing import (noise_stays_dark, process_image,
                                                   process_windows)
from tactile_drake.sensor.kernels import draw_span
from tactile_drake.sensor.optics import (NO_DRAWS, read_noise_draws, render_image,
                                         render_windows)


def measure(layout: DomeLayout, optics: OpticsParams, calibration: Calibration,
            true_loads_E, previous_centroids_mm, rng) -> dict:
    """Render, process and calibrate one sample (every 100 ms on the device).

    Args:
        layout, optics: the sensor; calibration must have been made for both
            (ValueError otherwise).
        true_loads_E: (N, 3) true (shear_x, shear_y, normal) per element frame [N]
            (element_loads.element_loads()["loads_E"]).
        previous_centroids_mm: (N, 2) "centroid_mm" of the previous sample, or
            None on the first sample.
        rng: numpy.random.Generator for the read noise (may be None when
            draws_noise(optics, true_loads_E) is False).
    Returns dict with
        "forces_E": (N, 3) measured (F_x, F_y, F_z) in each element frame [N]
            (eq. 2); all 0 for elements without a spot;
        "centroid_mm": (N, 2) (x_G, y_G) from the rest position [mm], NaN without
            a spot (pass it back as previous_centroids_mm);
        "displacement_mm": (N, 2) (dx_G, dy_G) [mm] (eqs. 8-9), 0 unless the spot
            exists on both samples;
        "G": (N,) [grey level * mm^2]; "detected": (N,) bool.
    The CCD image is render_image(layout, optics, true_loads_E, rng) for rng in the
    state it had here. When the read noise never passes the pixel threshold (the
    default optics) only the loaded elements' windows are rendered and processed:
    the image holds the same values there, and dg = 0 everywhere else.
    """
    calibration.check_compatible(layout, optics)
    if noise_stays_dark(optics):
        loaded = np.flatnonzero(np.asarray(true_loads_E)[:, 2] > 0.0)
        if not loaded.size:
            return _no_spots(layout.n_elements)
        result = _measure_loaded_windows(layout, optics, true_loads_E, loaded,
                                         previous_centroids_mm, rng)
    else:
        result = process_image(render_image(layout, optics, true_loads_E, rng), layout,
                               optics, previous_centroids_mm)
    result["forces_E"] = calibration.forces(result["G"], result["centroid_mm"])
    return result


def draws_noise(optics: OpticsParams, true_loads_E) -> bool:
    """Whether measure() draws read noise for these loads: not without noise, nor
    when no element is loaded and the noise alone never passes the pixel threshold
    (every window is dark, nothing needs rendering)."""
    if optics.read_noise_sigma == 0.0:
        return False
    return not noise_stays_dark(optics) or bool(np.any(np.asarray(true_loads_E)[:, 2] > 0.0))


def _no_spots(n):
    """measure()'s result when every window is dark."""
    return {"G": np.zeros(n), "detected": np.zeros(n, dtype=bool),
            "centroid_mm": np.full((n, 2), np.nan), "displacement_mm": np.zeros((n, 2)),
            "forces_E": np.zeros((n, 3))}


def _measure_loaded_windows(layout, optics, true_loads_E, loaded, previous_centroids_mm,
                            rng):
    """process_image of render_image's image, from the windows of the loaded elements
    `loaded` alone (valid when noise_stays_dark: every other pixel reads dg = 0)."""
    draw, start = NO_DRAWS, 0
    if optics.read_noise_sigma > 0.0:
        # Only the draws from the loaded windows' first pixel to their last.
        start, last = draw_span(camera_geometry(layout, optics).flat_span, loaded)
        draw = read_noise_draws(rng, last + 1, start)
    # Unrendered pixels and the padding read as background (dg = 0), like the image's.
    windows, _ = render_windows(layout, optics, true_loads_E, loaded, draw, start)
    return process_windows(windows, loaded, layout, optics, previous_centroids_mm)
