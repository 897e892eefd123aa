"""The stiffness comparison (seed 001 Fig. 4): the Delta F replay on synthetic logs, the
experiment's settings, and both objects grasped end to end."""

import json

import numpy as np
import pytest

from tactile_drake.analysis.stiffness_metrics import object_signals, replay_classifier
from tactile_drake.app.cli import main
from tactile_drake.control.finger_controller import FingerMode
from tactile_drake.control.stiffness import STIFFNESS_CLASSES, UNCLASSIFIED, StiffnessConfig
from tactile_drake.errors import ScenarioError
from tactile_drake.experiments import stiffness
from tactile_drake.experiments.scenario import load_scenario
from tactile_drake.runs.registry import run_experiment

N = 41


def _logs(totals, classify_from, classify_to, period=0.1, control=0.025):
    """Synthetic logs: finger totals (T, 2) N spread over element 0, sampled every
    `period`; mode CLASSIFY on [classify_from, classify_to)."""
    t = np.arange(len(totals)) * period
    signals = {}
    for k in (1, 2):
        F = np.zeros((len(t), N, 3))
        F[:, 0, 2] = totals[:, k - 1]
        signals[f"finger{k}_sensor.measured_forces"] = F.reshape(len(t), -1)
        signals[f"finger{k}_sensor.measured_forces.t"] = t
    tc = np.arange(int(round(t[-1] / control)) + 1) * control
    mode = np.where((tc >= classify_from - 1e-9) & (tc < classify_to - 1e-9),
                    FingerMode.CLASSIFY, FingerMode.GRASP)
    signals["finger_controller.mode"] = mode[:, None].astype(float)
    signals["finger_controller.mode.t"] = tc
    return signals


def test_replay_takes_the_increment_between_the_first_two_requested_samples():
    totals = np.zeros((20, 2))
    totals[:, 0] = np.arange(20) * 0.03  # finger 1: +0.03 N per sample
    totals[:, 1] = np.arange(20) * 0.10  # finger 2: +0.10 N per sample
    delta_F, index, t_latch = replay_classifier(_logs(totals, 0.5, 1.0), StiffnessConfig())
    # The update at 0.6 s reads the request stamped 0.575 s and the samples of 0.5 s (the
    # reference), the one at 0.7 s those of 0.6 s: the larger finger's increment.
    assert delta_F == pytest.approx(0.10)
    assert STIFFNESS_CLASSES[index] == "hard" and t_latch == pytest.approx(0.7)


def test_replay_soft_below_threshold_and_unclassified_without_request():
    totals = np.tile((np.arange(20) * 0.05)[:, None], (1, 2))
    delta_F, index, _ = replay_classifier(_logs(totals, 0.3, 0.8), StiffnessConfig())
    assert delta_F == pytest.approx(0.05) and STIFFNESS_CLASSES[index] == "soft"
    assert replay_classifier(_logs(totals, 5.0, 5.0), StiffnessConfig()) == (
        None, UNCLASSIFIED, None)


def test_object_signals_strip_the_prefix():
    signals = {"paper_box.truth": 1, "paper_box.truth.t": 2, "wood_block.truth": 3}
    assert object_signals(signals, "paper_box") == {"truth": 1, "truth.t": 2}


@pytest.mark.parametrize("override, message", [
    ("stiffness_experiment.objects=[rubber_duck]",
     r"'stiffness_experiment.objects\[0\]' must be one of 'aluminium_block'"),
    ("stiffness_experiment.objects=[sinusoid_object]", "got 'sinusoid_object'"),
    ("stiffness_experiment.objects=[]",
     r"'stiffness_experiment.objects' must be a list of 1 to \d values"),
    ("stiffness_experiment.objects=[paper_box, paper_box]", "must not repeat"),
])
def test_bad_settings_fail_with_a_clear_message(override, message):
    with pytest.raises(ScenarioError, match=message):
        load_scenario(overrides=[override], defaults=stiffness.default_scenario())


def test_aluminium_is_hard_and_paper_box_soft():
    """7 s per object is enough to classify (contact about 3 s and 5 s in)."""
    scenario = load_scenario(overrides=["duration_s=7"], defaults=stiffness.default_scenario())
    metrics = run_experiment("stiffness", scenario, progress=False).metrics
    aluminium, paper = (metrics["objects"][k] for k in ("aluminium_block", "paper_box"))
    assert aluminium["stiffness_class"] == "hard" and aluminium["delta_F_N"] >= 0.08
    assert paper["stiffness_class"] == "soft" and paper["delta_F_N"] < 0.08
    assert aluminium["replay_matches_classifier"] and paper["replay_matches_classifier"]
    assert metrics["classes_correct"]


@pytest.mark.slow
def test_full_run_writes_its_run_directory_and_reanalyses(tmp_path):
    out = tmp_path / "stiffness"
    assert main(["run", "stiffness", "--out", str(out), "--quiet"]) == 0
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["classes_correct"]
    assert all(m["lifted"] and m["emergency_stop_time_s"] is None
               for m in metrics["objects"].values())
    assert (out / "figures" / "normal_force_distribution.png").stat().st_size > 0
    assert main(["analyze", str(out)]) == 0
    assert json.loads((out / "metrics.json").read_text()) == metrics
