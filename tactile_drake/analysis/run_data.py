"""A run directory as an object, for people who analyse logged signals:

    run = tactile_drake.load_run("runs/transfer-paper-box")
    t, F = run.signal("finger1_sensor.measured_forces")   # (T,), (T, 41, 3)
    run.truth.p_AG_O                                      # (T, 3), at run.times("truth")
    run.to_pandas("plant.arm_state")                      # time, quantity, joint, value

Everything is read and checked once, by `load_run`: a missing, partial or foreign
directory, a corrupt file or an invalid scenario raises RunDataError naming the file;
asking for a signal the run did not log names the signal and the run's experiment.
"""

import functools
import json
import zipfile
import zlib
from pathlib import Path

import numpy as np

from tactile_drake.arm import geometry as geo
from tactile_drake.analysis.signals import ELEMENT_COMPONENTS
from tactile_drake.errors import RunDataError  # noqa: F401 (raised here, re-exported)
from tactile_drake.experiments.run_directory import PARTIAL_SUFFIX, RUN_FILES
from tactile_drake.experiments.scenario import load_scenario
from tactile_drake.station.truth_probe import TRUTH_FIELDS, truth_view

XYZ = ("x", "y", "z")
# Signals whose per-sample vector has a fixed meaning, by their last two name parts.
NAMED_LAYOUTS = {
    "plant.arm_state": (("quantity", ("q", "v")), ("joint", geo.ALL_JOINTS)),
    "arm_interface.R_AG_FG": (("row", XYZ), ("column", XYZ)),  # logged row-major
    "truth": (("field", tuple(TRUTH_FIELDS)), ("component", XYZ)),
}


class Signals(dict):
    """name -> array as logged (each signal X with its sample times in X.t); a missing
    name raises RunDataError instead of KeyError."""

    def __init__(self, arrays, source, experiment):
        super().__init__(arrays)
        self._source, self._experiment = source, experiment

    def __missing__(self, name):
        raise RunDataError(f"{self._source}: missing signal '{name}' — not a run that "
                           f"logs it? (this is a '{self._experiment}' run)")


class Run:
    """One run directory, read by `load_run`.

    Attributes: path (Path), scenario (Scenario), metrics (dict), experiment (str, from
    metrics.json), signals (Signals: name -> array as logged), elements (the sensor's
    DomeLayout: theta, phi (N,) rad, p_SE (N, 3) m, ring_index (N,), ...), names (the
    logged signals, without their '.t' times), truth (Truth of (T, 3) arrays by field).
    """

    def __init__(self, path, scenario, metrics, signals):
        self.path = path
        self.scenario = scenario
        self.metrics = metrics
        self.experiment = metrics["experiment"]
        self.signals = signals
        self.names = sorted(k for k in signals if not k.endswith(".t"))

    def __repr__(self):
        return f"Run('{self.path}', experiment='{self.experiment}', {len(self.names)} signals)"

    @functools.cached_property
    def elements(self):
        return self.scenario.sensor.make_layout()

    @property
    def truth(self):
        return truth_view(self.signals["truth"])

    def times(self, name):
        """(T,) s: the sample times of signal `name`."""
        return self.signals[f"{name}.t"]

    def axes(self, name):
        """((axis name, labels), ...) of one sample of `name`, after the time axis."""
        values, parts = self.signals[name], name.split(".")
        port = parts[-1]
        for key in (".".join(parts[-2:]), port):  # a stiffness run prefixes '<object>.'
            if key in NAMED_LAYOUTS:
                return NAMED_LAYOUTS[key]
        elements = tuple(range(len(self.elements.theta)))
        if port in ELEMENT_COMPONENTS:
            return ("element", elements), ("component", ELEMENT_COMPONENTS[port])
        if port == "G":  # one brightness per element
            return (("element", elements),)
        if values.ndim == 1 or values.shape[1] == 1:
            return ()
        return (("component", tuple(range(values.shape[1]))),)

    def signal(self, name):
        """(t (T,) s, values (T, ...)) of signal `name`, shaped as it means: a sensor's
        measured_forces / true_loads (T, N, 3), displacements (T, N, 2), G (T, N);
        plant.arm_state (T, 2, 11) [q|v, joint]; arm_interface.R_AG_FG (T, 3, 3);
        truth (T, 7, 3) [field, xyz]; one-value signals (T,); others (T, k)."""
        t, values = self.times(name), self.signals[name]
        shape = tuple(len(labels) for _, labels in self.axes(name))
        try:
            return t, values.reshape((len(t),) + shape)
        except ValueError:
            raise RunDataError(f"{self.path / 'signals.npz'}: signal '{name}' of shape "
                               f"{values.shape} does not hold {shape} per sample") from None

    def joint(self, name):
        """(t (T,) s, q (T,) rad, v (T,) rad/s) of one arm joint (arm_geometry names)."""
        if name not in geo.ALL_JOINTS:
            raise RunDataError(f"unknown joint '{name}'; joints: {', '.join(geo.ALL_JOINTS)}")
        t, x = self.signal("plant.arm_state")
        i = geo.ALL_JOINTS.index(name)
        return t, x[:, 0, i], x[:, 1, i]

    def to_pandas(self, name):
        """A tidy DataFrame of signal `name`: one row per sample and value, columns
        `time` (s), one column per axis of the sample (e.g. `element`, `component`;
        `quantity`, `joint` for plant.arm_state; `field`, `component` for truth), and
        `value`; per-element signals also carry each element's `theta`, `phi` (rad)."""
        import pandas as pd

        t, values = self.signal(name)
        axes = self.axes(name)
        grid = np.meshgrid(np.arange(len(t)), *(np.arange(len(lab)) for _, lab in axes),
                           indexing="ij")
        columns = {"time": t[grid[0].ravel()]}
        for (axis, labels), index in zip(axes, grid[1:]):
            columns[axis] = np.asarray(labels)[index.ravel()]
        if axes and axes[0][0] == "element":
            columns["theta"] = self.elements.theta[columns["element"]]
            columns["phi"] = self.elements.phi[columns["element"]]
        columns["value"] = values.ravel()
        return pd.DataFrame(columns)


def load_run(path):
    """The run directory at `path` as a Run (see the module docstring)."""
    path = Path(path)
    if path.name.endswith(PARTIAL_SUFFIX):
        raise RunDataError(f"'{path}' is a partial run directory: the run writing it did "
                           "not finish")
    if not path.exists():
        partial = path.with_name(path.name + PARTIAL_SUFFIX)
        hint = f" (an unfinished run left '{partial}')" if partial.exists() else ""
        raise RunDataError(f"run directory '{path}' does not exist{hint}")
    if not path.is_dir():
        raise RunDataError(f"'{path}' is not a run directory")
    for name in RUN_FILES:
        if not (path / name).is_file():
            raise RunDataError(f"'{path}' is not a complete run directory: {name} is missing")
    metrics = _read_metrics(path / "metrics.json")
    try:
        scenario = load_scenario(path / "scenario.yaml")
    except (ValueError, RuntimeError) as e:
        raise RunDataError(f"{path / 'scenario.yaml'}: invalid scenario: {e}") from None
    signals = Signals(_read_signals(path / "signals.npz"), path / "signals.npz",
                      metrics["experiment"])
    return Run(path, scenario, metrics, signals)


def _read_metrics(file):
    try:
        metrics = json.loads(file.read_text())
    except (ValueError, OSError) as e:  # JSONDecodeError and UnicodeDecodeError included
        raise RunDataError(f"{file}: not readable as JSON ({e})") from None
    if not isinstance(metrics, dict) or not isinstance(metrics.get("experiment"), str):
        raise RunDataError(f"{file}: not a run's metrics (no 'experiment' name)")
    return metrics


def _read_signals(file):
    try:
        with np.load(file, allow_pickle=False) as data:
            arrays = {k: data[k] for k in data.files}
    except (zipfile.BadZipFile, zlib.error, ValueError, OSError, EOFError) as e:
        raise RunDataError(f"{file}: corrupt or truncated ({type(e).__name__}: {e})") \
            from None
    for name, values in arrays.items():
        if name.endswith(".t"):
            continue
        t = arrays.get(f"{name}.t")
        if t is None or t.ndim != 1 or len(t) != len(values):
            raise RunDataError(f"{file}: signal '{name}' has no sample times '{name}.t' "
                               "of its length")
    return arrays
