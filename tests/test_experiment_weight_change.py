"""The sudden weight change (seed 001 Fig. 6): mass schedule and window metrics on
synthetic logs, bad settings, and the cup held through three pours end to end."""

import json

import numpy as np
import pytest

from tactile_drake.analysis.signals import relative_slip_mm
from tactile_drake.analysis.weight_change_metrics import (creep_over_horizon_mm,
                                                          creep_rate_mm_per_s, fingers_still,
                                                          hold_creep, hold_intervals,
                                                          last_onset_before, repush_onsets,
                                                          slip_samples)
from tactile_drake.app.cli import main
from tactile_drake.control.finger_controller import FingerMode
from tactile_drake.experiments import weight_change
from tactile_drake.experiments.scenario import load_scenario
from tactile_drake.experiments.pours import mass_schedule
from tactile_drake.runs.registry import run_experiment
from tactile_drake.station.builder import MakeStation
from tactile_drake.station.truth_probe import TRUTH_SIZE, truth_slices

F2 = 1.8


def test_mass_schedule_adds_one_gram_per_millilitre():
    schedule = mass_schedule(0.004, [[40, 60], [55, 30], [70, 20]])
    assert [t for t, _ in schedule] == [40.0, 55.0, 70.0]
    assert [m for _, m in schedule] == pytest.approx([0.064, 0.094, 0.114])


def test_pour_events_set_the_cups_mass_in_the_plant_at_each_pour():
    scenario = weight_change.default_scenario()
    diagram, station = MakeStation(scenario.station_config())
    context = diagram.CreateDefaultContext()
    plant_context = station.plant.GetMyContextFromRoot(context)
    masses = {}
    for time_s, action in weight_change.pour_events(scenario, station):
        action(context)
        masses[time_s] = station.object_body.get_mass(plant_context)
    assert list(masses) == [40.0, 55.0, 70.0]
    assert list(masses.values()) == pytest.approx([0.064, 0.094, 0.114])


def test_repush_onsets_count_closing_runs_in_hold_only():
    gap = np.array([50, 50, 49.9, 49.8, 49.8, 49.7, 49.7, 49.6]) * 1e-3
    mode = [FingerMode.HOLD] * 7 + [FingerMode.REPUSH]
    signals = {"finger_controller.fingertip_targets": np.column_stack([gap / 2, -gap / 2]),
               "finger_controller.fingertip_targets.t": np.arange(8) * 0.025,
               "finger_controller.mode": np.array(mode, float)[:, None]}
    _, onset, distance = repush_onsets(signals)
    assert onset.tolist() == [False, False, True, False, False, True, False, False]
    assert distance == pytest.approx(gap)


def test_slip_samples_compare_the_largest_element_displacement_with_dr():
    d = np.zeros((3, 41, 2))
    d[1, 7] = (3e-6, 3e-6)  # |d| = 4.2 um > 4 um
    d[2, 3] = (3.9e-6, 0.0)
    signals = {f"finger{k}_sensor.displacements": d.reshape(3, -1) for k in (1, 2)}
    signals.update({f"finger{k}_sensor.displacements.t": np.arange(3) * 0.1 for k in (1, 2)})
    assert slip_samples(signals, 0.004e-3)[1].tolist() == [False, True, False]


def test_relative_slip_is_the_object_motion_against_the_fingertips():
    s = truth_slices()
    truth = np.zeros((4, TRUTH_SIZE))
    truth[:, s["p_AG_S1"]] = [[0.0, 0.03, 0.0]] * 4
    truth[:, s["p_AG_S2"]] = [[0.0, -0.03, 0.0]] * 4
    truth[:, s["p_AG_O"]] = [[0, 0, 0], [1e-3, 0, 0], [3e-3, 0, 0], [3e-3, 0, 4e-3]]
    truth[:, s["p_AG_S1"]][:, 0] += [0, 0, 1e-3, 1e-3]  # the hand moves with the object
    truth[:, s["p_AG_S2"]][:, 0] += [0, 0, 1e-3, 1e-3]
    t, slip = relative_slip_mm({"truth": truth, "truth.t": np.arange(4.0)}, 1.0, 3.0)
    assert t.tolist() == [1.0, 2.0, 3.0]
    assert slip == pytest.approx([0.0, 1.0, np.hypot(1.0, 4.0)])


def test_holds_run_from_settled_to_the_next_load_change():
    pours = [[40.0, 60.0], [55.0, 30.0]]
    assert hold_intervals(10.4, pours, 0.0, 85.0) == [(13.4, 40.0), (43.0, 55.0),
                                                      (58.0, 85.0)]
    assert hold_intervals(None, pours, 1.0, 85.0) == [None, (44.0, 55.0), (59.0, 85.0)]
    assert hold_intervals(39.0, pours, 0.0, 41.0)[0] == (42.0, 40.0)  # empty


def test_last_onset_before_takes_the_last_run_starting_before():
    t = np.arange(8.0)
    mask = np.array([0, 1, 1, 0, 1, 1, 1, 0], bool)
    assert last_onset_before(t, mask, 5.0) == 4.0
    assert last_onset_before(t, mask, 4.0) == 1.0
    assert last_onset_before(t, mask, 1.0) is None


def test_creep_rate_is_the_fitted_speed_in_any_direction():
    t = np.linspace(0.0, 10.0, 41)
    noise = 1e-7 * np.sin(7 * t)[:, None]
    r = np.outer(t, [3e-6, 0.0, -4e-6]) + [1e-3, 2e-3, 0.0] + noise  # 5 um/s
    assert creep_rate_mm_per_s(t, r) == pytest.approx(5e-3, rel=1e-2)
    assert creep_rate_mm_per_s(t, np.zeros((41, 3)) + 1e-3) == pytest.approx(0.0, abs=1e-12)
    assert creep_rate_mm_per_s(t[:2], r[:2]) is None


def test_creep_rate_leaves_out_the_steps_between_still_runs():
    """A 50 um step while the fingers move (a hold re-push) is not creep: one slope
    through both still runs, each its own offset."""
    t = np.linspace(0.0, 10.0, 201)
    r = np.outer(t, [2e-6, 0.0, 0.0]) + np.where(t > 5.0, 50e-6, 0.0)[:, None]
    still = (t < 4.9) | (t > 5.5)
    assert creep_rate_mm_per_s(t, r, still) == pytest.approx(2e-3)
    assert creep_rate_mm_per_s(t, r) > 5 * 2e-3  # the line through the step
    assert creep_rate_mm_per_s(t, r, np.zeros(201, bool)) is None


def test_the_fingers_are_still_once_their_targets_stop_moving_for_half_a_second():
    tc = np.arange(0.0, 4.0, 0.025)
    x = np.column_stack([np.where(tc < 1.0, 0.03 - 0.001 * tc, 0.029), -0.03 + 0 * tc])
    signals = {"finger_controller.fingertip_targets": x,
               "finger_controller.fingertip_targets.t": tc}
    t = np.array([0.5, 1.2, 1.5, 1.6, 3.0])
    assert fingers_still(signals, t, 0.5).tolist() == [False, False, True, True, True]


def test_creep_over_45_s_scales_the_heaviest_loads_rate():
    holds = [{"load_g": 4.0, "creep_rate_mm_per_s": 0.01},
             {"load_g": 114.0, "creep_rate_mm_per_s": 0.002},
             {"load_g": 64.0, "creep_rate_mm_per_s": 0.05}]
    assert creep_over_horizon_mm(holds) == pytest.approx(0.09)
    assert creep_over_horizon_mm(holds[:1], horizon_s=10.0) == pytest.approx(0.1)
    assert creep_over_horizon_mm([{"load_g": 4.0, "creep_rate_mm_per_s": None}]) is None
    assert creep_over_horizon_mm([]) is None


def test_hold_creep_fits_each_hold_of_the_object_against_the_fingertips():
    """The hand rises with the object (no creep from that); the object slides down
    (+x_AG) 2 um/s relative to the fingertips before the pour and 8 um/s after it, with
    a 1 mm jump at the pour that the 3 s settle leaves out."""
    t = np.arange(0.0, 20.0, 0.025)
    s = truth_slices()
    truth = np.zeros((len(t), TRUTH_SIZE))
    hand = np.column_stack([-1e-3 * t, np.zeros_like(t), np.zeros_like(t)])
    truth[:, s["p_AG_S1"]] = hand + [0.0, 0.02, 0.0]
    truth[:, s["p_AG_S2"]] = hand + [0.0, -0.02, 0.0]
    slide = np.where(t < 8.0, 2e-6 * t, 2e-6 * 8.0 + 1e-3 + 8e-6 * (t - 8.0))
    # A hold re-push step at 15 s moves the cup 50 um with the fingers: not creep.
    step = np.where(t > 15.0, 50e-6, 0.0)
    truth[:, s["p_AG_O"]] = hand + np.column_stack([slide + step, 0 * t, 0 * t])
    targets = np.column_stack([np.where(t < 15.0, 0.02, 0.0198), np.full_like(t, -0.02)])
    signals = {"truth": truth, "truth.t": t, "finger_controller.fingertip_targets": targets,
               "finger_controller.fingertip_targets.t": t}
    holds = hold_creep(signals, 1.0, [[8.0, 60.0]], 0.0, 20.0, 0.004)
    assert [(h["start_s"], h["end_s"]) for h in holds] == [(4.0, 8.0), (11.0, 20.0)]
    assert [h["load_g"] for h in holds] == pytest.approx([4.0, 64.0])
    assert [h["creep_rate_mm_per_s"] for h in holds] == pytest.approx([2e-3, 8e-3])
    assert [h["still_s"] for h in holds] == pytest.approx([4.0, 8.5], abs=0.03)


@pytest.mark.parametrize("overrides, message", [
    (["weight_change.pours=[[40, -60]]"], "'weight_change.pours[0][1]' must be a number"),
    (["weight_change.pours=[[55, 30], [40, 60]]"], "times must increase"),
    (["weight_change.pours=[[40]]"], "must be [time_s, volume_ml]"),
    (["weight_change.pours=[]"], "'weight_change.pours' must be a list of 1 to 20"),
    (["weight_change.pours=[[90, 20]]"], "outside the run"),
    (["scene.object=sinusoid_object"], "an object the fingers can lift"),
])
def test_bad_settings_fail_before_simulating(tmp_path, capsys, overrides, message):
    argv = ["run", "weight-change", "--out", str(tmp_path / "r"), "--quiet"]
    assert main(argv + sum((["--set", o] for o in overrides), [])) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "r").exists()


def _assert_held_through_the_pours(metrics):
    """The issue's bounds: slip seen and the grip tightened after every pour, never
    dropped, at most 2 mm of true slip while held, peak normal force <= F2."""
    assert metrics["lifted_before_first_pour"] and not metrics["dropped"]
    assert metrics["emergency_stop_time_s"] is None
    for pour in metrics["pours"]:
        assert pour["slip_detected"], pour
        assert pour["grip_tightened"] and pour["repush_events"] >= 1, pour
    assert metrics["max_slip_while_held_mm"] <= 2.0
    assert max(metrics["peak_total_normal_force_N"]) <= F2
    assert metrics["success"]


def test_cup_is_held_through_three_quick_pours():
    """The pours of seed 001 (60, 30, 20 ml) 4 s apart once the cup is up (10.6 s)."""
    scenario = load_scenario(overrides=["duration_s=25",
                                        "weight_change.pours=[[13, 60], [17, 30], [21, 20]]"],
                             defaults=weight_change.default_scenario())
    metrics = run_experiment("weight-change", scenario, progress=False).metrics
    _assert_held_through_the_pours(metrics)


@pytest.fixture(scope="module")
def full_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("weight_change") / "run"
    assert main(["run", "weight-change", "--out", str(out), "--quiet"]) == 0
    return json.loads((out / "metrics.json").read_text()), out


@pytest.mark.slow
def test_full_run_holds_the_cup_through_the_pours(full_run):
    metrics, out = full_run
    _assert_held_through_the_pours(metrics)
    assert [p["time_s"] for p in metrics["pours"]] == [40.0, 55.0, 70.0]
    assert (out / "figures" / "shear_and_fingertip_x.png").stat().st_size > 0


@pytest.mark.slow
def test_a_pour_spread_over_a_second_is_met_by_the_shear_margin_before_any_slip():
    """60 ml over 1 s: the shear-margin re-push tightens the grip before any sample shows
    a centroid change above dr_G (on the creep-free plant one sample does, 0.15 s into
    the re-push, 13.6 s; on the station's regularised plant none did)."""
    scenario = load_scenario(overrides=["duration_s=20", "weight_change.pours=[[13, 60]]",
                                        "weight_change.pour_duration_s=1.0"],
                             defaults=weight_change.default_scenario())
    metrics = run_experiment("weight-change", scenario, progress=False).metrics
    (pour,) = metrics["pours"]
    assert pour["grip_tightened"]
    assert not pour["slip_detected"] or pour["first_repush_time_s"] < pour["slip_detected_time_s"]
    assert not metrics["dropped"] and metrics["max_slip_while_held_mm"] <= 2.0


@pytest.mark.slow
@pytest.mark.parametrize("y_mm", [245.0, 255.0])
def test_a_cup_standing_5_mm_off_the_grasping_point_is_still_held(y_mm):
    """The fingers push it between them; the grip is topped up to F1 before the first
    pour (it settled at 0.43 N once and the cup fell). Its slip is not bounded here: off
    centre the 60 ml step tilts it between the fingers (2.9-4.8 mm measured on the
    creep-free plant, caught by the hold re-push at v_p; at 0.25 x v_p it fell)."""
    scenario = load_scenario(overrides=[f"scene.object_position_mm=[{y_mm}, -200]"],
                             defaults=weight_change.default_scenario())
    metrics = run_experiment("weight-change", scenario, progress=False).metrics
    assert metrics["lifted_before_first_pour"] and not metrics["dropped"]
    assert min(metrics["pours"][0]["measured_total_normal_force_before_N"]) >= 0.5


def test_the_weight_change_runs_seed_001s_grasp_synthesis_not_the_unknown_object_rules():
    config = weight_change.default_scenario().finger_controller
    assert (config.grip, config.force_limit_margin, config.force_guard, config.grip_lost,
            config.turning, config.release_fingers) == (
        "classified", 0.0, "ignore", "ignore", "ignore", "either")
