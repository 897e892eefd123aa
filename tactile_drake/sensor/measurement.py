"""One sensor sample: true element loads -> CCD image -> measured element forces."""

from __future__ import annotations

import functools
import operator

import numpy as np

from tactile_drake.sensor.kernels import noise as noise_kernels
from tactile_drake.sensor.kernels import windows as window_kernels
from tactile_drake.sensor.calibration import Calibration
from tactile_drake.sensor.camera import SPOT_REACH_EDGES, OpticsParams, camera_geometry
from tactile_drake.sensor.dome import DomeLayout
from tactile_drake.sensor.image_processing import (increment_table, noise_stays_dark,
                                                   process_image)
from tactile_drake.sensor.optics import (edge_lookup, lit_pixels_clip, noise_tables,
                                         render_image, window_word_runs)

_NO_PREVIOUS = np.zeros((0, 2))
_NO_ENTROPY = np.zeros(0, dtype=np.uint32)
_JUMP = 256  # the read noise's generator jumps in steps of 1 and of 256 words


def entropy_words(noise_seed) -> np.ndarray:
    """The uint32 words numpy.random.SeedSequence takes from noise_seed, a
    non-negative int or a sequence of them (each int's words, low first; 0 is one
    word)."""
    words = []
    for value in (noise_seed,) if isinstance(noise_seed, (int, np.integer)) else noise_seed:
        value = operator.index(value)  # an integer (SeedSequence refuses floats too)
        if value < 0:
            raise ValueError(f"noise seed {noise_seed!r}: expected non-negative integers")
        words.append(value & 0xFFFFFFFF)
        value >>= 32
        while value:
            words.append(value & 0xFFFFFFFF)
            value >>= 32
    return np.array(words, dtype=np.uint32)


class Measurement:
    """measure() for one sensor: its layout, optics and calibration (checked
    compatible here, ValueError otherwise), their arrays gathered once."""

    def __init__(self, layout: DomeLayout, optics: OpticsParams, calibration: Calibration):
        calibration.check_compatible(layout, optics)
        self.layout, self.optics, self.calibration = layout, optics, calibration
        # When the read noise never passes the pixel threshold (the default optics)
        # only the loaded elements' windows are rendered and processed: the image
        # holds the same values there, and dg = 0 everywhere else.
        self.windows_only = noise_stays_dark(optics)
        self._brightening_scale = -1.0 / optics.contact_force_N
        self._shearing_scale = 1.0 / optics.shear_force_scale_N
        geometry = camera_geometry(layout, optics)
        table, c, c0 = edge_lookup(optics)
        tip2 = optics.spot_tip_radius_mm ** 2
        n_pixels = optics.image_size_px ** 2
        g, f = calibration.curves()
        self._constants = (
            np.array([tip2, optics.spot_radius_max_mm ** 2 - tip2, optics.collapse_force_N,
                      optics.spot_brightness, optics.shear_u_max_mm]),
            np.array([SPOT_REACH_EDGES * optics.spot_edge_mm, geometry.radius_step_mm,
                      optics.background_level + 0.5, c, c0,
                      SPOT_REACH_EDGES * optics.spot_edge_mm], dtype=np.float32),
            geometry.pixels_within, geometry.flat_index, geometry.e_mm,
            geometry.element_pixel_area_mm2, n_pixels,
            noise_tables(optics)[0] if optics.read_noise_sigma > 0.0
            else np.zeros(0, np.float32),
            *window_word_runs(optics, geometry), noise_kernels.pcg64_jumps(_JUMP, 1),
            noise_kernels.pcg64_jumps(n_pixels // (4 * _JUMP) + 1, _JUMP),
            table, lit_pixels_clip(optics), np.uint8(optics.background_level),
            increment_table(optics), float(optics.detection_threshold))
        self._curves = tuple(
            array for curves in (g, f) for array in (
                np.stack([curves.shifted, curves.slope, curves.intercept]), curves.offset,
                np.stack([curves.first, curves.last])))

    def __call__(self, true_loads_E, previous_centroids_mm, noise_seed) -> dict:
        """measure(layout, optics, calibration, true_loads_E, previous_centroids_mm,
        noise_seed) for this sensor."""
        if not self.windows_only:
            result = process_image(
                render_image(self.layout, self.optics, true_loads_E,
                             np.random.default_rng(noise_seed)),
                self.layout, self.optics, previous_centroids_mm)
            result["forces_E"] = self.calibration.forces(result["G"], result["centroid_mm"])
            return result
        loads = np.asarray(true_loads_E, dtype=float)
        # Transcendental functions in numpy, for every element (the kernels' docstring).
        brightening = np.expm1(loads[:, 2] * self._brightening_scale)
        shearing = np.tanh(loads[:, :2] * self._shearing_scale)
        previous = (_NO_PREVIOUS if previous_centroids_mm is None
                    else np.asarray(previous_centroids_mm, dtype=float))
        if noise_seed is None:
            if self.optics.read_noise_sigma > 0.0 and np.any(loads[:, 2] > 0.0):
                raise ValueError("measure: a loaded sample with read noise needs a "
                                 "noise_seed")
            entropy = _NO_ENTROPY
        else:
            entropy = entropy_words(noise_seed)
        forces, G, detected, centroid, displacement = window_kernels.measure_windows(
            loads, brightening, shearing, entropy, *self._constants,
            previous, *self._curves)
        return {"G": G, "detected": detected, "centroid_mm": centroid,
                "displacement_mm": displacement, "forces_E": forces}


@functools.lru_cache(maxsize=8)
def _measurement(layout, optics, calibration):
    return Measurement(layout, optics, calibration)


def measure(layout: DomeLayout, optics: OpticsParams, calibration: Calibration,
            true_loads_E, previous_centroids_mm, noise_seed) -> dict:
    """Render, process and calibrate one sample (every 100 ms on the device).

    Args:
        layout, optics: the sensor; calibration must have been made for both
            (ValueError otherwise).
        true_loads_E: (N, 3) true (shear_x, shear_y, normal) per element frame [N]
            (element_loads.element_loads()["loads_E"]).
        previous_centroids_mm: (N, 2) "centroid_mm" of the previous sample, or
            None on the first sample.
        noise_seed: the read noise's seed, a non-negative int or a sequence of them:
            the image is render_image(layout, optics, true_loads_E,
            numpy.random.default_rng(noise_seed)); None when nothing needs noise
            (read_noise_sigma == 0, or no element loaded and noise_stays_dark).
    Returns dict with
        "forces_E": (N, 3) measured (F_x, F_y, F_z) in each element frame [N]
            (eq. 2); all 0 for elements without a spot;
        "centroid_mm": (N, 2) (x_G, y_G) from the rest position [mm], NaN without
            a spot (pass it back as previous_centroids_mm);
        "displacement_mm": (N, 2) (dx_G, dy_G) [mm] (eqs. 8-9), 0 unless the spot
            exists on both samples;
        "G": (N,) [grey level * mm^2]; "detected": (N,) bool.
    When the read noise never passes the pixel threshold (the default optics) only
    the loaded elements' windows are rendered and processed, in
    kernels.windows.measure_windows, the noise drawn there (kernels.noise.noise_words);
    otherwise the whole image.
    """
    return _measurement(layout, optics, calibration)(true_loads_E, previous_centroids_mm,
                                                     noise_seed)
