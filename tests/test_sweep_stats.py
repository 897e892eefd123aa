"""Intervals and tests of the sweep report against closed forms."""

import math

import numpy as np
import pytest

from tactile_drake.sweep.stats import (binned_success, mcnemar_exact,
                                       paired_difference_interval, wilson_interval)


def wilson_closed_form(k, n, z=1.959963984540054):
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return centre - half, centre + half


@pytest.mark.parametrize("k,n", [(0, 10), (9, 24), (95, 100), (100, 100)])
def test_wilson_interval_matches_the_closed_form(k, n):
    assert wilson_interval(k, n) == pytest.approx(wilson_closed_form(k, n), abs=1e-9)


def test_wilson_interval_of_no_trials_is_undefined():
    assert all(math.isnan(v) for v in wilson_interval(0, 0))


def test_mcnemar_counts_discordant_pairs_and_gives_the_exact_p():
    a = np.array([1, 1, 1, 1, 1, 1, 0, 1], bool)
    b = np.array([0, 0, 0, 0, 0, 1, 0, 1], bool)
    result = mcnemar_exact(a, b)
    assert (result["a_only"], result["b_only"]) == (5, 0)
    assert result["p_value"] == pytest.approx(2 * 0.5 ** 5)
    assert mcnemar_exact(a, a)["p_value"] == 1.0


def test_paired_difference_interval_brackets_the_mean_difference():
    rng = np.random.default_rng(3)
    a = rng.random(200) < 0.8
    b = rng.random(200) < 0.5
    mean, low, high = paired_difference_interval(a, b)
    assert mean == pytest.approx(a.mean() - b.mean())
    assert low < mean < high and high - low < 0.3
    assert paired_difference_interval(a, a) == (0.0, 0.0, 0.0)


def test_binned_success_counts_every_value_once():
    values = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]
    success = [1, 1, 0, 1, 0, 0]
    bins = binned_success(values, success, bins=3)
    assert [b["n"] for b in bins] == [2, 2, 2]
    assert [b["successes"] for b in bins] == [2, 1, 0]
    assert bins[0]["low"] == 0.0 and bins[-1]["high"] == 5.0


def test_the_report_splits_drawn_objects_by_feasibility():
    import pandas as pd
    from tactile_drake.sweep.report import report_markdown, summarize
    nan = float("nan")
    rows = [  # (feasible, success, cause, halted, grip lost at, dropped, drop mm, peak N)
        (True, True, None, False, nan, False, 0.0, 1.2),
        (True, False, "dropped", False, nan, True, 17.0, 1.4),
        (False, False, "too_heavy", True, nan, False, 0.0, 1.4),
        (False, False, "unholdable", True, nan, False, 0.0, 1.9),   # past F2: not safe
        (False, False, "emergency_stop", True, nan, False, 0.0, 1.6),  # halted holding
        (False, False, "grip_lost", True, 60.0, False, 0.0, 1.3)]   # lost: not safe
    table = pd.DataFrame([{
        "trial": i, "variant": "default", "success": ok, "cause": cause,
        "metric.feasibility.feasible": feasible, "metric.halted": halted,
        "metric.grip_lost_time_s": lost, "metric.dropped": dropped,
        "metric.drop_height_mm": drop, "metric.peak_total_normal_force_N[0]": peak,
        "metric.peak_total_normal_force_N[1]": 1.0,
        "metric.feasibility.weight_N": 0.5 * (i + 1),
        "metric.feasibility.combined_friction": 1.0}
        for i, (feasible, ok, cause, halted, lost, dropped, drop, peak) in enumerate(rows)])
    entry = summarize(table, ["default"])["variants"]["default"]["feasibility"]
    assert (entry["feasible"]["successes"], entry["feasible"]["trials"]) == (1, 2)
    assert (entry["infeasible_safe"]["successes"], entry["infeasible_safe"]["trials"]) == (2, 4)
    assert entry["dropped_from_above_5mm"] == 1 and entry["largest_drop_mm"] == 17.0
    assert entry["feasible_causes"] == {"dropped": 1}
    # m g / (2 mu): 0.25 N and 0.5 N, in the first two bins.
    assert [b["trials"] for b in entry["by_force_per_finger_N"]] == [1, 1, 0, 0, 0]
    text = report_markdown(summarize(table, ["default"]), "", [])
    assert "| default | 1/2 = 50.0 % [9.5, 90.5] | 2/4 = 50.0 % [15.0, 85.0] | 1 (17.0 mm)" in text


def test_the_report_scores_the_stiffness_class_by_the_drawn_modulus():
    import pandas as pd
    from tactile_drake.sweep.report import report_markdown, summarize
    rows = [(2e5, "soft", "soft"), (2e5, "soft", "hard"), (1e6, "", "hard"),
            (3e7, "hard", "hard")]
    table = pd.DataFrame([{"trial": i, "variant": "default", "success": True, "cause": None,
                           "param.scene.object_hydroelastic_modulus": E,
                           "metric.expected_stiffness_class": expected,
                           "metric.stiffness_class": measured}
                          for i, (E, expected, measured) in enumerate(rows)])
    bins = summarize(table, ["default"])["variants"]["default"]["classification"]
    assert [(b["successes"], b["trials"]) for b in bins] == [(1, 2), (1, 1), (0, 0), (1, 1)]
    text = report_markdown(summarize(table, ["default"]), "", [])
    assert "| default | 1/2 = 50.0 % [9.5, 90.5] | 1/1 = 100.0 % [20.7, 100.0] | 0/0 |" in text
    assert "E > 5e+06 Pa" in text
