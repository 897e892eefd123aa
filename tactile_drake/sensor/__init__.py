"""Optical three-axis tactile sensor: dome geometry, contact -> element loads,
CCD optics, image processing (eqs. 5-9) and calibration (eq. 2).

Each stage is a pure function of arrays; ``measure`` chains optics, image
processing and calibration for one 100 ms sample.
"""

from tactile_drake.sensor.calibration import (Calibration, load_default_calibration,
                                              run_calibration, write_default_calibration)
from tactile_drake.sensor.camera import OpticsParams, camera_geometry
from tactile_drake.sensor.dome import DomeLayout, dense_layout, displacement_E_to_S
from tactile_drake.sensor.element_loads import element_loads
from tactile_drake.sensor.image_processing import process_image
from tactile_drake.sensor.measurement import measure
from tactile_drake.sensor.optics import render_image

__all__ = ["Calibration", "DomeLayout", "OpticsParams", "camera_geometry", "dense_layout",
           "displacement_E_to_S", "element_loads", "load_default_calibration", "measure",
           "process_image", "render_image", "run_calibration", "write_default_calibration"]
