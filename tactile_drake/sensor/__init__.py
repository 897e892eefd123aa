"""Optical three-axis tactile sensor: dome geometry, contact -> element loads,
CCD optics, image processing (eqs. 5-9) and calibration (eq. 2).

Each stage is a pure function of arrays; ``measure`` chains optics, image
processing and calibration for one 100 ms sample. The Drake systems
(``OpticalTactileSensor`` with its ``AddToBuilder``, ``TaxelVisualizer``) and the
typed ``SensorConfig`` are imported on first use.
"""

from tactile_drake.sensor.calibration import (Calibration, load_default_calibration,
                                              run_calibration, write_default_calibration)
from tactile_drake.sensor.camera import OpticsParams, camera_geometry
from tactile_drake.sensor.dome import (DomeLayout, dense_layout, displacement_E_to_S,
                                       wrench_S)
from tactile_drake.sensor.element_loads import element_loads
from tactile_drake.sensor.image_processing import process_image
from tactile_drake.sensor.measurement import measure
from tactile_drake.sensor.optics import render_image

_LAZY = {"OpticalTactileSensor": "tactile_drake.sensor.system",
         "SensorConfig": "tactile_drake.sensor.config",
         "TaxelVisualizer": "tactile_drake.sensor.taxels"}

__all__ = ["Calibration", "DomeLayout", "OpticalTactileSensor", "OpticsParams",
           "SensorConfig", "TaxelVisualizer", "camera_geometry", "dense_layout",
           "displacement_E_to_S", "element_loads", "load_default_calibration", "measure",
           "process_image", "render_image", "run_calibration", "wrench_S",
           "write_default_calibration"]


def __getattr__(name):
    if name in _LAZY:
        import importlib
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'tactile_drake.sensor' has no attribute '{name}'")


def __dir__():
    return sorted(list(globals()) + list(_LAZY))
