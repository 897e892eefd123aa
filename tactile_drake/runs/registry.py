"""The experiment registry and the two library calls every front end shares: the command
line, `reproduce` and the sweep runner all run an experiment with `run_experiment` and
re-analyse a run directory with `reanalyze`; none of them builds argv for another.

An `Experiment` record names what `tactile-drake run NAME` does: its default scenario,
the checks only the whole scenario can fail, the simulation, the metrics and the
figures. This module sits above both the experiment builders and the analysis, and is
the only one that joins them: builders never import analysis, analysis never imports a
builder.
"""

import contextlib
import dataclasses as dc
import types
import typing
from pathlib import Path


from tactile_drake.analysis import (exploration_figures, exploration_metrics, push_figures,
                                    push_metrics, stiffness_figures, stiffness_metrics,
                                    transfer_figures, transfer_metrics,
                                    weight_change_figures, weight_change_metrics)
from tactile_drake.analysis.run_data import load_run
from tactile_drake.errors import RunDataError, RunDirectoryError, UnknownExperimentError
from tactile_drake.experiments import (exploration, push, squeeze_demo, stiffness, transfer,
                                       weight_change)
from tactile_drake.experiments.runner import timing_metrics, write_run
from tactile_drake.experiments.scenario import Scenario, validate
from tactile_drake.experiments.run_directory import (check_file_target, check_target, write_file,
                                         write_metrics, writer_lock)

# Facts of the run, not of its signals: `reanalyze` keeps them as recorded.
TIMING_KEYS = ("sim_time_s", "wall_time_s", "real_time_factor", "ended_by")


def _no_check(scenario):
    pass


def _no_labels(scenario):
    return {}


def _duration_s(scenario):
    return scenario.duration_s


def _object_label(scenario):
    return {"object": scenario.scene.object}


@dc.dataclass(frozen=True)
class Experiment:
    """One experiment, as `tactile-drake run NAME` runs it.

    name: the CLI name, also metrics.json's "experiment".
    default_scenario: () -> Scenario that --scenario files and --set overrides start from.
    simulate: (scenario, meshcat, progress) -> (signals, RunTiming): build the
        diagram(s) and run them; signals map each logged name X to its samples and
        X + '.t' to their times.
    analyze: (signals, scenario) -> metrics dict, from the logged signals alone (so
        `reanalyze` can recompute them).
    figures: (signals, scenario, figures_dir) -> None, writes the PNGs.
    check: (scenario) -> None, raises ScenarioError for settings only the whole scenario
        shows wrong; runs before anything is built or started.
    labels: (scenario) -> scenario facts recorded beside the metrics (e.g. the object).
    simulated_time_s: (scenario) -> the most a run simulates (its duration_s caps;
        reproduce schedules the longest runs first).
    """
    name: str
    default_scenario: typing.Callable[[], Scenario]
    simulate: typing.Callable
    analyze: typing.Callable[[dict, Scenario], dict]
    figures: typing.Callable
    check: typing.Callable[[Scenario], None] = _no_check
    labels: typing.Callable[[Scenario], dict] = _no_labels
    simulated_time_s: typing.Callable[[Scenario], float] = _duration_s

    def metrics(self, signals, scenario):
        """metrics.json's content without the timing: the name, the labels, the analysis."""
        return {"experiment": self.name, **self.labels(scenario),
                **self.analyze(signals, scenario)}


_EXPERIMENTS = {}
EXPERIMENTS = types.MappingProxyType(_EXPERIMENTS)  # name -> Experiment, read-only


def register(experiment):
    """Add an Experiment under its name (a name is registered once)."""
    if experiment.name in _EXPERIMENTS:
        raise ValueError(f"experiment '{experiment.name}' is already registered")
    _EXPERIMENTS[experiment.name] = experiment
    return experiment


def get_experiment(name):
    """The registered Experiment `name`, or UnknownExperimentError listing the valid ones."""
    if name not in _EXPERIMENTS:
        raise UnknownExperimentError(f"unknown experiment '{name}'; valid: "
                                     f"{', '.join(sorted(_EXPERIMENTS))}")
    return _EXPERIMENTS[name]


# In the order `tactile-drake run --help` lists them.
register(Experiment(
    "transfer", transfer.default_scenario, transfer.simulate, transfer_metrics.compute,
    transfer_figures.plot, check=transfer.check_scenario, labels=_object_label))
register(Experiment(
    "stiffness", stiffness.default_scenario, stiffness.simulate, stiffness_metrics.compute,
    stiffness_figures.plot, simulated_time_s=stiffness.simulated_time_s))
register(Experiment(
    "weight-change", weight_change.default_scenario, weight_change.simulate,
    weight_change_metrics.compute, weight_change_figures.plot,
    check=weight_change.check_scenario, labels=_object_label))
register(Experiment(
    "push", push.default_scenario, push.simulate, push_metrics.compute, push_figures.plot,
    check=push.check_scenario,
    labels=lambda scenario: {"object": scenario.scene.object,
                             "where": scenario.push.where}))
register(Experiment(
    "exploration", exploration.default_scenario, exploration.simulate,
    exploration_metrics.compute, exploration_figures.plot, check=exploration.check_scenario))
register(Experiment(
    "demo", squeeze_demo.default_scenario, squeeze_demo.simulate, squeeze_demo.analyze,
    squeeze_demo.plot_demo, check=squeeze_demo.check_scenario, labels=_object_label))


@dc.dataclass
class RunResult:
    """What `run_experiment` returns. out_dir and html are None when nothing was written."""
    experiment: str
    scenario: Scenario
    metrics: dict  # as in metrics.json, timing included
    signals: dict  # as in signals.npz
    out_dir: Path = None
    html: Path = None


def _start_meshcat(meshcat, html):
    """The Meshcat to draw into: the caller's, a new one when asked for (True) or when a
    replay is to be written, else None."""
    if meshcat is None or meshcat is False:
        if html is None:
            return None
        # Only recorded for the replay: its server listens on loopback alone.
        from pydrake.geometry import Meshcat, MeshcatParams
        return Meshcat(MeshcatParams(host="localhost"))
    if meshcat is True:
        from pydrake.geometry import StartMeshcat
        return StartMeshcat()
    return meshcat


def check_run(name, scenario, out_dir=None, *, overwrite=False, html=None):
    """Every check `run_experiment` makes before it builds anything: the experiment's
    name, the scenario's fields, the experiment's own check, the run directory and the
    replay file's folder. Returns the Experiment; raises ScenarioError or
    RunDirectoryError naming what is wrong."""
    experiment = get_experiment(name)
    validate(scenario)
    experiment.check(scenario)
    if out_dir is not None:
        check_target(out_dir, overwrite)
    if html is not None:
        check_file_target(html, "replay file")
    return experiment


def run_experiment(name, scenario, out_dir=None, *, overwrite=False, meshcat=None,
                   html=None, progress=True):
    """Run experiment `name` on `scenario` and return its RunResult.

    Everything that can be checked is checked first, before anything is built or
    Meshcat starts: the name, the scenario (fields, then the experiment's own check),
    the run directory `out_dir` (refused if it exists, unless `overwrite`) and the
    folder of the `html` replay. With out_dir=None nothing is written (a sweep keeps the
    result in memory); otherwise the run directory is staged and published whole.
    meshcat: a pydrake Meshcat to draw into, or True to start one (an html replay starts
    one when none is given). progress: print the simulation's progress to stderr.
    """
    experiment = check_run(name, scenario, out_dir, overwrite=overwrite, html=html)
    out_dir = None if out_dir is None else Path(out_dir)
    html = None if html is None else Path(html)
    # One writer per run directory while it is simulated and published.
    with writer_lock(out_dir) if out_dir is not None else contextlib.nullcontext():
        meshcat = _start_meshcat(meshcat, html)
        signals, timing = experiment.simulate(scenario, meshcat, progress)
        metrics = {**experiment.metrics(signals, scenario), **timing_metrics(timing)}
        if out_dir is not None:
            write_run(out_dir, scenario, signals, metrics,
                      lambda figures_dir: experiment.figures(signals, scenario, figures_dir),
                      overwrite)
    if html is not None:
        write_file(html, meshcat.StaticHtml(), "replay file")
    return RunResult(name, scenario, metrics, signals, out_dir, html)


def reanalyze(run_dir):
    """Recompute metrics.json and figures/ of a run directory from its signals.npz and
    scenario.yaml, without simulating; return the new metrics. The recorded timing is
    kept: wall time is a property of the run, not of its signals."""
    run = load_run(run_dir)
    run_dir, scenario, recorded, signals = run.path, run.scenario, run.metrics, run.signals
    name = recorded.get("experiment")
    if name not in _EXPERIMENTS:
        raise RunDirectoryError(f"{run_dir / 'metrics.json'}: unknown experiment {name!r}")
    experiment = _EXPERIMENTS[name]
    try:
        metrics = {**experiment.metrics(signals, scenario),
                   **{k: recorded[k] for k in TIMING_KEYS if k in recorded}}
    except (IndexError, ValueError, KeyError, TypeError) as e:
        if isinstance(e, RunDirectoryError):
            raise
        # The arrays were read, but they are not what a '<name>' run logs.
        raise RunDataError(f"{run_dir / 'signals.npz'}: the signals do not fit a '{name}' "
                           f"run ({type(e).__name__}: {e})") from None
    try:
        with writer_lock(run_dir):
            (run_dir / "figures").mkdir(exist_ok=True)
            experiment.figures(signals, scenario, run_dir / "figures")
            write_metrics(run_dir / "metrics.json", metrics)
    except OSError as e:
        raise RunDirectoryError(f"cannot write into run directory '{run_dir}': "
                                f"{e.strerror or e}") from None
    return metrics
