"""The failure taxonomy: each cause from the metrics that define it."""

import numpy as np
import pytest

from tactile_drake.analysis.transfer_metrics import safe_end_times
from tactile_drake.control.finger_controller import FingerMode
from tactile_drake.sweep.outcomes import FAILURE_CAUSES, SAFE_CAUSES, transfer_outcome

F2 = 1.8


def good_metrics(**changes):
    metrics = {"emergency_stop_time_s": None, "peak_total_normal_force_N": [0.7, 0.6],
               "lifted": True, "dropped": False, "release_time_s": 90.0,
               "release_delay_s": 0.2, "released_on_ground": True,
               "stiffness_class": "soft"}
    return {**metrics, **changes}


def test_a_good_transfer_succeeds():
    assert transfer_outcome(good_metrics(), F2, "soft") == (True, None)


@pytest.mark.parametrize("changes,cause", [
    ({"emergency_stop_time_s": 12.0}, "emergency_stop"),
    ({"peak_total_normal_force_N": [1.9, 0.5]}, "crushed"),
    ({"too_heavy_time_s": 45.3, "lifted": False, "release_time_s": None}, "too_heavy"),
    ({"grip_lost_time_s": 60.1, "release_time_s": None}, "grip_lost"),
    ({"lifted": False}, "not_lifted"),
    ({"carry_contact_time_s": 70.2, "release_time_s": None}, "blocked"),
    ({"dropped": True}, "dropped"),
    ({"release_time_s": None, "release_delay_s": None, "ended_by": "duration_s"},
     "timeout"),
    ({"release_time_s": None, "release_delay_s": None}, "never_released"),
    # The run ended itself (the arm halted for good, the object still): not the cap.
    ({"release_time_s": None, "release_delay_s": None, "ended_by": "done"},
     "never_released"),
    ({"release_delay_s": -0.6}, "released_in_air"),
    ({"release_delay_s": None}, "released_in_air"),  # released, never touched
    ({"release_delay_s": 1.4}, "released_late"),
    ({"released_on_ground": False}, "not_on_ground"),
    ({"stiffness_class": "hard"}, "misclassified"),
])
def test_each_failure_names_its_cause(changes, cause):
    assert transfer_outcome(good_metrics(**changes), F2, "soft") == (False, cause)


def test_the_earliest_failure_names_the_trial():
    metrics = good_metrics(peak_total_normal_force_N=[2.5, 2.0], dropped=True,
                           release_delay_s=3.0)
    assert transfer_outcome(metrics, F2, "soft") == (False, "crushed")


def test_no_expected_class_means_no_misclassification():
    assert transfer_outcome(good_metrics(stiffness_class="hard"), F2, "") == (True, None)


def test_the_causes_are_unique():
    assert len(set(FAILURE_CAUSES)) == len(FAILURE_CAUSES)


def test_too_heavy_and_unholdable_are_the_safe_ends_and_f2_still_comes_first():
    assert SAFE_CAUSES == ("too_heavy", "unholdable")
    assert set(SAFE_CAUSES) <= set(FAILURE_CAUSES)
    metrics = good_metrics(unholdable_time_s=61.0)
    assert transfer_outcome(metrics, F2, "soft") == (False, "unholdable")
    metrics = good_metrics(unholdable_time_s=61.0, peak_total_normal_force_N=[1.9, 1.0])
    assert transfer_outcome(metrics, F2, "soft") == (False, "crushed")
    metrics = good_metrics(too_heavy_time_s=45.3, peak_total_normal_force_N=[1.9, 1.0])
    assert transfer_outcome(metrics, F2, "soft") == (False, "crushed")


@pytest.mark.parametrize("modes, expected", [
    (["HOLD", "TOO_HEAVY", "LET_GO", "GAVE_UP"], (1.0, None)),
    (["HOLD", "HOLD", "HOLD", "GAVE_UP"], (3.0, None)),   # slid out, left standing
    (["HOLD", "UNHOLDABLE", "LET_GO", "GAVE_UP"], (None, 1.0)),
    (["HOLD", "PIVOT_HOLD", "REGRASP_OPEN", "HOLD"], (None, None))])
def test_a_safe_end_is_too_heavy_or_unholdable_never_both(modes, expected):
    mode = np.array([FingerMode[m] for m in modes])
    assert safe_end_times(np.arange(4.0), mode) == expected
