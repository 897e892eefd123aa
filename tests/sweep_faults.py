"""A sweep plugin for the tests: the experiment 'faults' misbehaves as its scenario's
random_seed says (0 fine, 1 raises, 2 aborts the process, 3 hangs, 4 gives NaN)."""

import os
import time

from tactile_drake.experiments.runner import ENDED_BY_CAP, RunTiming
from tactile_drake.experiments.scenario import Scenario
from tactile_drake.runs.registry import EXPERIMENTS, Experiment, register


def simulate(scenario, meshcat, progress):
    seed = scenario.random_seed
    if seed == 1:
        raise RuntimeError("this trial raises")
    if seed == 2:
        os.abort()  # as a C++ abort would
    if seed == 3:
        time.sleep(3600)
    return {"x": [float("nan") if seed == 4 else 1.0]}, RunTiming(0.01, 0.01, ENDED_BY_CAP)


def analyze(signals, scenario):
    return {"value": signals["x"][0], "success": True}


if "faults" not in EXPERIMENTS:
    register(Experiment("faults", lambda: Scenario(duration_s=0.01), simulate, analyze,
                        lambda signals, scenario, figures_dir: None))
