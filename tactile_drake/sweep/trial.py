"""One trial: a pure function of (spec, trial index, variant) -> one result row.

The row holds the value each drawn key had in the scenario that ran (`param.<key>`: the
draw, or the variant's value where the variant overrides that key), every metric
(`metric.<key>`, nested keys dotted, lists indexed), the outcome (`success`, `cause`),
`error` text, and timing. Runs in a trial process (isolation.py), so a C++ abort ends
only that process.
"""

import json
import math
import re
import time
import traceback

from tactile_drake.sweep.outcomes import generic_outcome, transfer_outcome
from tactile_drake.sweep.spec import draw_trial, load_plugins, trial_overrides

# Columns that depend on the machine, not on the trial (left out when comparing sweeps).
TIMING_COLUMNS = ("wall_time_s", "simulation_wall_time_s", "overhead_s", "worker",
                  "metric.wall_time_s", "metric.real_time_factor")


def flatten(metrics, prefix="metric."):
    """Nested dicts dotted, lists indexed: {'a': {'b': [1, 2]}} -> {'metric.a.b[0]': 1, ...}."""
    flat = {}

    def walk(value, key):
        if isinstance(value, dict):
            for k, v in value.items():
                walk(v, f"{key}.{k}" if key else str(k))
        elif isinstance(value, (list, tuple)):
            for i, v in enumerate(value):
                walk(v, f"{key}[{i}]")
        else:
            flat[prefix + key] = value
    walk(metrics, "")
    return flat


def non_finite_metrics(metrics):
    """Dotted names of metrics that are NaN or infinite."""
    return [k for k, v in flatten(metrics, "").items()
            if isinstance(v, float) and not math.isfinite(v)]


def outcome(experiment, metrics, scenario):
    """(success, cause) of a finished trial."""
    if experiment == "transfer":
        from tactile_drake.station.objects import expected_stiffness
        # A fixed grip classifies nothing, so it cannot misclassify.
        classifies = scenario.finger_controller.grip == "classified"
        expected = expected_stiffness(scenario.scene) if classifies else ""
        return transfer_outcome(metrics, scenario.finger_controller.max_force, expected)
    return generic_outcome(metrics)


_KEY = re.compile(r"^(?P<path>[^\[\]]+)(?P<indices>(\[\d+\])*)$")


def scenario_value(scenario, key, default):
    """The value at dotted `key` (`a.b[1]`) of `scenario`, or `default` when the key
    does not name a plain (JSON) value there."""
    match = _KEY.match(key)
    if not match:
        return default
    value = scenario
    try:
        for part in match["path"].split("."):
            value = getattr(value, part)
        for i in re.findall(r"\[(\d+)\]", match["indices"]):
            value = value[int(i)]
        json.dumps(value, allow_nan=True)
    except (AttributeError, IndexError, KeyError, TypeError, ValueError):
        return default
    return value


def ran_params(spec, index, scenario):
    """key -> the value each drawn key had in the scenario that ran."""
    return {key: scenario_value(scenario, key, value)
            for key, value in draw_trial(spec, index).items()}


def base_row(spec, index, variant, params=None):
    """The row's keys: trial, variant and `param.<key>` (the draws unless `params`)."""
    params = draw_trial(spec, index) if params is None else params
    return {"trial": index, "variant": variant,
            **{f"param.{k}": v for k, v in params.items()}}


def error_row(spec, index, variant, message, wall_time_s=float("nan"), params=None):
    """The row of a trial that did not finish (raised, aborted, hung, NaN)."""
    return {**base_row(spec, index, variant, params), "success": False, "cause": "error",
            "error": message, "wall_time_s": wall_time_s}


def run_trial(spec, index, variant, signals_dir=None, on_start=None):
    """Simulate trial `index` of `variant` in this process; return its row. Errors of
    the trial itself (bad scenario, a raise) come back as an error row. `on_start(params)`
    is called once the scenario is loaded, as the simulation starts."""
    from tactile_drake.sweep import experiments_api as api
    start = time.perf_counter()
    params = None
    try:
        load_plugins(spec)
        scenario = api.load_trial_scenario(spec, trial_overrides(spec, index, variant))
        params = ran_params(spec, index, scenario)
        if on_start is not None:
            on_start(params)
        metrics = api.run(spec.experiment, scenario, signals_dir)
        bad = non_finite_metrics(metrics)
        if bad:
            raise FloatingPointError(f"non-finite metrics: {', '.join(bad[:5])}")
    except Exception as e:  # the sweep records every trial's failure and goes on
        last = traceback.extract_tb(e.__traceback__)[-1:]
        where = f" at {last[0].filename}:{last[0].lineno}" if last else ""
        return error_row(spec, index, variant, f"{type(e).__name__}: {e}{where}",
                         time.perf_counter() - start, params)
    success, cause = outcome(spec.experiment, metrics, scenario)
    wall = time.perf_counter() - start
    simulated = metrics.get("wall_time_s", float("nan"))
    return {**base_row(spec, index, variant, params), "success": success, "cause": cause,
            "error": "", "wall_time_s": wall, "simulation_wall_time_s": simulated,
            "overhead_s": wall - simulated, **flatten(metrics)}
