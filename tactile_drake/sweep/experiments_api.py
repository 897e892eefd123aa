"""The sweep's view of the experiments: default scenarios, scenario loading, running."""

from tactile_drake.scenario import load_scenario


def _experiments():
    from tactile_drake.cli import _experiments as experiments
    return experiments()


def default_scenario(name):
    return _experiments()[name].default_scenario()


def load_trial_scenario(spec, overrides):
    return load_scenario(spec.scenario_file or None, overrides,
                         defaults=default_scenario(spec.experiment))


def run(name, scenario, out_dir=None):
    module = _experiments()[name]
    signals, metrics, make_figures = module.run(scenario, None, progress=False)
    if out_dir is not None:
        from tactile_drake.experiments.runner import write_run
        write_run(out_dir, scenario, signals, metrics, make_figures)
    return metrics
