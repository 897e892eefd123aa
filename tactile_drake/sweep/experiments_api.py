"""The sweep's view of the experiments: the registry's default scenarios, scenario
loading with a trial's overrides, and `run_experiment` writing nothing (or, with
--keep-signals, the trial's own run directory)."""

from tactile_drake.experiments.scenario import load_scenario
from tactile_drake.runs.registry import get_experiment, run_experiment


def default_scenario(name):
    return get_experiment(name).default_scenario()


def load_trial_scenario(spec, overrides):
    return load_scenario(spec.scenario_file or None, overrides,
                         defaults=default_scenario(spec.experiment))


def run(name, scenario, out_dir=None):
    """The trial's metrics (timing included). A run directory already at `out_dir` is a
    rerun trial's (its row was never written) and is replaced."""
    return run_experiment(name, scenario, out_dir, overwrite=True, progress=False).metrics
