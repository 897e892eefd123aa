"""Timing of one sensor sample (render + image processing + calibration)."""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from tactile_drake.sensor.calibration import run_calibration
from tactile_drake.sensor.camera import OpticsParams
from tactile_drake.sensor.dome import DomeLayout, dense_layout
from tactile_drake.sensor.measurement import Measurement


def scaled_optics(layout: DomeLayout) -> OpticsParams:
    """Default optics scaled to a denser layout: spot sizes shrink and the image
    grows with the element footprint, so windows keep their size in pixels."""
    default = DomeLayout()
    scale = layout.footprint_diameter_m / default.footprint_diameter_m
    if scale >= 1.0:
        return OpticsParams()
    optics = OpticsParams()
    return dataclasses.replace(
        optics, image_size_px=int(np.ceil(optics.image_size_px / scale)),
        spot_radius_max_mm=optics.spot_radius_max_mm * scale,
        spot_edge_mm=optics.spot_edge_mm * scale,
        spot_tip_radius_mm=optics.spot_tip_radius_mm * scale,
        shear_u_max_mm=optics.shear_u_max_mm * scale,
        detection_threshold=optics.detection_threshold * scale ** 2)


def time_measure(n_elements_layout: int = 41, repeats: int = 200,
                 loaded_fraction: float = 1.0, seed: int = 0) -> float:
    """Median wall time [s] of one measurement (measure(), as a sensor runs it).

    Args:
        n_elements_layout: element count (41 -> the paper's layout, else
            dome.dense_layout with scaled_optics).
        repeats: timed calls.
        loaded_fraction: fraction of elements under load (1.0 = worst case: every
            window rendered); loaded elements carry 1 N normal, 0.3 N shear.
    A quick calibration for the layout is made first (not timed).
    """
    layout = dense_layout(n_elements_layout)
    optics = scaled_optics(layout)
    calibration = run_calibration(optics, seed=seed, layout=layout, n_frames=1,
                                  n_normal=4, n_shear=2)
    rng = np.random.default_rng(seed)
    loads_E = np.zeros((layout.n_elements, 3))
    loaded = rng.permutation(layout.n_elements)[: int(round(loaded_fraction
                                                             * layout.n_elements))]
    loads_E[loaded] = (0.3, 0.0, 1.0)
    measure = Measurement(layout, optics, calibration)
    previous = measure(loads_E, None, (seed, 0))["centroid_mm"]
    times = []
    for k in range(repeats):
        start = time.perf_counter()
        previous = measure(loads_E, previous, (seed, k + 1))["centroid_mm"]
        times.append(time.perf_counter() - start)
    return float(np.median(times))
