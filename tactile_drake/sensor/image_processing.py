"""From the CCD image to per-element G, centroid and per-sample displacement.

Uses only the image plus static knowledge: the window geometry (camera.py) and the
background level of the reference (unloaded) frame.

* Increment dg(x, y) = max(grey - background - pixel_threshold, 0): the
  reference frame's level plus a noise margin is subtracted, so unlit pixels
  count 0 and a pixel's contribution varies continuously with its grey value
  (a hard cut would make pixels near the margin flicker in and out of the sum,
  which dominates centroid noise). The measurement area S of eq. (5) is the
  set of window pixels with dg > 0.
* G = sum(dg) * dS (eq. 5 without C_v, which the calibration curve g absorbs),
  with dS the pixel area mapped onto the dome surface (pixel_mm^2 / cos theta),
  so G is in grey level * mm^2 and independent of where the element sits.
* Centroid (eqs. 6-7): dg-weighted mean over S, un-projected to the element
  plane: x_G along x_E (meridional), y_G along y_E (azimuthal), in mm, relative to
  the element's rest position. The un-projection is linear, so it commutes with
  the weighted mean and is applied per pixel (precomputed).
* An element is loaded when G >= detection_threshold; otherwise it has no spot,
  G is reported as 0 and its centroid as NaN. The threshold is set where the
  spot is bright enough for a precise centroid (camera.py, optics.py), so a
  spot too faint to locate is not reported rather than reported noisily.
* Displacement (eqs. 8-9): dx_G(t) = x_G(t) - x_G(t-1) when the spot exists on
  both samples; 0 otherwise. In particular the sample on which a spot first
  appears reports 0 (there is no previous centroid to difference against).
"""

from __future__ import annotations

import functools

import numpy as np

from tactile_drake.sensor.camera import OpticsParams, camera_geometry
from tactile_drake.sensor.dome import DomeLayout
from tactile_drake.sensor.kernels.windows import window_moments
from tactile_drake.sensor.optics import noise_tables


@functools.lru_cache(maxsize=8)
def increment_table(optics: OpticsParams):
    """dg for each 8-bit grey value (a look-up replaces per-pixel arithmetic)."""
    grey = np.arange(256, dtype=np.float32)
    return np.maximum(grey - np.float32(optics.background_level + optics.pixel_threshold),
                      np.float32(0.0))


@functools.lru_cache(maxsize=8)
def noise_stays_dark(optics: OpticsParams) -> bool:
    """Whether read noise alone never passes the pixel threshold (dg = 0 on every
    unlit pixel): then an unloaded element's window reads G = 0 and no spot, and
    only the loaded elements' windows need processing."""
    if optics.read_noise_sigma == 0.0:
        return True
    return not increment_table(optics)[noise_tables(optics)[1]].any()


def process_image(image, layout: DomeLayout, optics: OpticsParams,
                  previous_centroids_mm=None) -> dict:
    """Eqs. (5)-(9) per element.

    Args:
        image: (H, W) uint8 CCD image.
        layout, optics: static geometry the image was taken with.
        previous_centroids_mm: (N, 2) centroids of the previous sample (NaN where
            that sample had no spot), or None on the first sample.
    Returns dict with
        "G": (N,) integrated grey value [grey level * mm^2], 0 when unloaded;
        "detected": (N,) bool;
        "centroid_mm": (N, 2) (x_G, y_G) in the element frame [mm], NaN when unloaded;
        "displacement_mm": (N, 2) (dx_G, dy_G) [mm], 0 unless loaded on both samples.
    """
    geometry = camera_geometry(layout, optics)
    size = optics.image_size_px
    image = np.asarray(image)
    if image.shape != (size, size):
        raise ValueError(f"image shape {image.shape} does not match the optics' "
                         f"{size}x{size} px")
    buffer = np.empty(size * size + 1, dtype=np.uint8)
    buffer[:-1] = image.ravel()
    buffer[-1] = optics.background_level
    # np.take is markedly faster than fancy indexing for these gathers.
    return process_windows(np.take(buffer, geometry.flat_index), None, layout, optics,
                           previous_centroids_mm)


def process_windows(windows, rows, layout: DomeLayout, optics: OpticsParams,
                    previous_centroids_mm=None) -> dict:
    """process_image from the window pixels (camera.py) of the elements `rows`, the
    others' windows being dark (G = 0, no spot), in kernels.windows.window_moments.

    Args:
        windows: (L, K) uint8 grey values of the windows' pixels, in
            CameraGeometry.flat_index order (padding at background level).
        rows: (L,) element indices of the windows, or None for all N in order.
        layout, optics, previous_centroids_mm: as process_image.
    Returns process_image's dict. The sums over a window's pixels are float32: their
    rounding (< 1e-5 relative, < 0.01 um on a centroid) is far below the read noise,
    and they cost a third of float64 ones.
    """
    geometry = camera_geometry(layout, optics)
    n = layout.n_elements
    previous = (np.zeros((0, 2)) if previous_centroids_mm is None
                else np.asarray(previous_centroids_mm, dtype=float))
    G, detected, centroid, displacement = window_moments(
        windows, np.arange(n) if rows is None else rows, windows.shape[1],
        increment_table(optics), geometry.e_mm, geometry.element_pixel_area_mm2,
        float(optics.detection_threshold), n, previous)
    return {"G": G, "detected": detected,
            "centroid_mm": centroid, "displacement_mm": displacement}
