"""A sweep plugin for the tests: the experiment 'faults' misbehaves as its scenario's
random_seed says (0 fine, 1 raises, 2 aborts the process, 3 hangs, 4 gives NaN, 5 takes
0.3 s, 6 reports its metric 'value' as text, not a number). A hang first writes the trial
process's pid to the file the environment variable FAULTS_HANG_MARKER names, if set.
A trial's 'label' metric is its scene.object, so a variant's override of a drawn key
shows in the metrics."""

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
        marker = os.environ.get("FAULTS_HANG_MARKER")
        if marker:
            with open(marker, "w") as handle:
                handle.write(str(os.getpid()))
        time.sleep(3600)
    if seed == 5:
        time.sleep(0.3)
    return ({"x": [float("nan") if seed == 4 else 1.0], "x.t": [0.0]},
            RunTiming(0.01, 0.01, ENDED_BY_CAP))


def analyze(signals, scenario):
    value = "text" if scenario.random_seed == 6 else float(signals["x"][0])
    return {"value": value, "label": scenario.scene.object, "success": True}


if "faults" not in EXPERIMENTS:
    register(Experiment("faults", lambda: Scenario(duration_s=0.01), simulate, analyze,
                        lambda signals, scenario, figures_dir: None))
