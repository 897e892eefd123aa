"""tactile_drake: a Drake simulation of a multi-fingered humanoid arm with optical
three-axis tactile sensors, reproducing Yussof, Ohka et al.

`tactile_drake.load_run(path)` reads a run directory (tactile_drake/analysis/run_data.py);
`tactile_drake.OpticalTactileSensor.AddToBuilder(...)` puts the tactile sensor in your own
diagram, configured by `tactile_drake.SensorConfig` (docs/sensor.md). Each is imported on
first use, so `import tactile_drake` stays light."""

_LAZY = {"load_run": "tactile_drake.analysis.run_data",
         "RunDataError": "tactile_drake.analysis.run_data",
         "OpticalTactileSensor": "tactile_drake.sensor.system",
         "SensorConfig": "tactile_drake.sensor.config",
         "TaxelVisualizer": "tactile_drake.sensor.taxels"}


def __getattr__(name):
    if name in _LAZY:
        import importlib
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'tactile_drake' has no attribute '{name}'")


def __dir__():
    return sorted(list(globals()) + list(_LAZY))
