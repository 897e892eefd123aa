"""One sensor sample: true element loads -> CCD image -> measured element forces."""

from __future__ import annotations

import numpy as np

from tactile_drake.sensor.calibration import Calibration
from tactile_drake.sensor.camera import OpticsParams
from tactile_drake.sensor.dome import DomeLayout
from tactile_drake.sensor.image_processing import process_image
from tactile_drake.sensor.optics import render_image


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
        rng: numpy.random.Generator for the read noise.
    Returns dict with
        "forces_E": (N, 3) measured (F_x, F_y, F_z) in each element frame [N]
            (eq. 2); all 0 for elements without a spot;
        "centroid_mm": (N, 2) (x_G, y_G) from the rest position [mm], NaN without
            a spot (pass it back as previous_centroids_mm);
        "displacement_mm": (N, 2) (dx_G, dy_G) [mm] (eqs. 8-9), 0 unless the spot
            exists on both samples;
        "G": (N,) [grey level * mm^2]; "detected": (N,) bool;
        "image": (H, W) uint8 CCD image.
    """
    calibration.check_compatible(layout, optics)
    image = render_image(layout, optics, true_loads_E, rng)
    result = process_image(image, layout, optics, previous_centroids_mm)
    forces_E = np.empty((layout.n_elements, 3))
    forces_E[:, :2] = calibration.shear_force(result["centroid_mm"])
    forces_E[:, 2] = calibration.normal_force(result["G"])
    result.update(forces_E=forces_E, image=image)
    return result
