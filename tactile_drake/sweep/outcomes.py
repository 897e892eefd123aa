"""One outcome per trial: success, or the first failure cause that applies (the sweep's
failure taxonomy). Pure functions of a trial's metrics, so `analyze` can redo them."""

from tactile_drake.experiments.runner import ENDED_BY_CAP

FAILURE_CAUSES = (
    "error",  # the trial raised, aborted, hung past its timeout or produced NaN
    "emergency_stop",  # the finger controller stopped at F2 (measured)
    "crushed",  # a true fingertip force passed F2
    "too_heavy",  # no grip within F2 held it: set back down and let go (a safe end)
    "unholdable",  # it still turned with no re-grasp left: set down and let go (safe)
    "grip_lost",  # it left the fingers while held; the arm stopped (grip_lost)
    "not_lifted",  # the object never rose 20 mm
    "blocked",  # the carry met something: the arm stopped, holding it (carry_contact)
    "dropped",  # it slid > 10 mm in the hand or met something before the descent
    "timeout",  # the run reached its duration_s cap before the fingers loosened
    "never_released",  # the fingers never loosened
    "released_in_air",  # loosened before the object touched the place surface
    "released_late",  # loosened more than 1 s after it touched
    "not_on_ground",  # released in time but not left resting, free and still
    "misclassified",  # the stiffness class is not the object's
)
RELEASE_DEADLINE_S = 1.0
# Not a success, but a safe end: counted apart from the failures.
SAFE_CAUSES = ("too_heavy", "unholdable")


def transfer_outcome(metrics, max_force_N, expected_class=""):
    """(success, cause): cause is None on success, else the first FAILURE_CAUSES entry
    that applies (in that order: the earliest, most basic failure names the trial)."""
    delay = metrics.get("release_delay_s")
    checks = (  # each a test of the metrics, evaluated in order
        ("emergency_stop", lambda: metrics.get("emergency_stop_time_s") is not None),
        ("crushed", lambda: max(metrics["peak_total_normal_force_N"]) > max_force_N),
        ("too_heavy", lambda: metrics.get("too_heavy_time_s") is not None),
        ("unholdable", lambda: metrics.get("unholdable_time_s") is not None),
        ("grip_lost", lambda: metrics.get("grip_lost_time_s") is not None),
        ("not_lifted", lambda: not metrics["lifted"]),
        ("blocked", lambda: metrics.get("carry_contact_time_s") is not None),
        ("dropped", lambda: metrics["dropped"]),
        ("timeout", lambda: metrics.get("release_time_s") is None
         and metrics.get("ended_by") == ENDED_BY_CAP),
        ("never_released", lambda: metrics.get("release_time_s") is None),
        ("released_in_air", lambda: delay is None or delay < 0.0),
        ("released_late", lambda: delay > RELEASE_DEADLINE_S),
        ("not_on_ground", lambda: not metrics["released_on_ground"]),
        ("misclassified", lambda: bool(expected_class)
         and metrics.get("stiffness_class") != expected_class),
    )
    for cause, failed in checks:
        if failed():
            return False, cause
    return True, None


def generic_outcome(metrics):
    """Experiments without a taxonomy of their own: their `success` flag, when they
    report one, else 'dropped' when they report that; otherwise a finished run counts."""
    if "success" in metrics:
        return bool(metrics["success"]), None if metrics["success"] else "failed"
    if metrics.get("dropped"):
        return False, "dropped"
    return True, None
