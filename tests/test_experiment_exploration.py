"""The exploration experiment (seed 002 Fig. 7): the object generated from the scenario's
profile and placed with its width along the closing direction, bad settings refused
before simulating, and closed-loop runs whose reconstructed contour matches the true
profile to 0.5 mm rms over a full period, for the default and another profile."""

import json

import numpy as np
import pytest

from tactile_drake.analysis.exploration_metrics import finger_signals
from tactile_drake.app.cli import main
from tactile_drake.errors import ScenarioError
from tactile_drake.experiments.exploration_config import ExplorationExperimentConfig
from tactile_drake.experiments import exploration
from tactile_drake.experiments.scenario import load_scenario
from tactile_drake.runs.registry import run_experiment
from tactile_drake.experiments.sinusoid_profile import SinusoidProfile, sinusoid_obj
from tactile_drake.station.model_package import MODELS_DIR
from tactile_drake.station.builder import hydroelastic_geometry_names
from tactile_drake.station.truth_probe import truth_slices

CONTOUR_RMS_LIMIT_MM = 0.5
F2 = ExplorationExperimentConfig().controller.upper_force


def _scenario(*overrides):
    """The experiment's default scenario with overrides, its duration fitted to the
    explored length."""
    scenario = load_scenario(overrides=overrides,
                             defaults=exploration.default_scenario())
    scenario.duration_s = exploration.required_duration_s(scenario.exploration)
    return scenario


def _obj_vertices(text):
    return np.array([[float(v) for v in line.split()[1:]]
                     for line in text.splitlines() if line.startswith("v ")])


def test_committed_mesh_is_the_default_profile():
    config = ExplorationExperimentConfig()
    committed = (MODELS_DIR / "objects" / "sinusoid_object.obj").read_text()
    assert committed == sinusoid_obj(config.object.profile(), config.object.thickness)


def test_generated_model_follows_the_scenario_profile(tmp_path):
    scenario = _scenario("exploration.object.min_width=0.012",
                         "exploration.object.max_width=0.020",
                         "exploration.object.periods=3")
    sdf = exploration.write_object_model(scenario.exploration, tmp_path)
    v = _obj_vertices((tmp_path / "sinusoid_object.obj").read_text())
    profile = SinusoidProfile(min_width=0.012, max_width=0.020, periods=3)
    np.testing.assert_allclose(np.abs(v[:, 1]), profile.half_width(v[:, 0]), atol=1e-6)
    assert (tmp_path / "sinusoid_object.obj").as_uri() in sdf.read_text()
    assert "rigid_hydroelastic" in sdf.read_text()


def test_object_lies_along_z_AG_with_its_width_along_y_AG():
    config = ExplorationExperimentConfig()
    X = exploration.X_AG_O(config)
    half, s, t = 0.004, config.start_position, config.object.thickness
    p_AG = X @ np.array([[s, s, s + 0.01], [half, -half, 0.0], [t / 2, t / 2, t / 2]])
    start = np.asarray(config.p_AG_FG_start)
    np.testing.assert_allclose(p_AG[:, 0], start + [0.0, -half, 0.0], atol=1e-12)
    np.testing.assert_allclose(p_AG[:, 1], start + [0.0, half, 0.0], atol=1e-12)
    np.testing.assert_allclose(p_AG[:, 2], start + [0.0, 0.0, -0.01], atol=1e-12)


def test_station_has_the_welded_rigid_hydroelastic_object(tmp_path):
    from pydrake.systems.framework import DiagramBuilder
    builder = DiagramBuilder()
    station, systems, _ = exploration.add_exploration_systems(
        builder, _scenario(), tmp_path)
    names = hydroelastic_geometry_names(station.scene_graph)
    assert names["sinusoid_object::body/collision"] == "rigid hydroelastic"
    assert "compliant" in names["arm::finger1_link3/dome"]
    assert station.plant.num_positions() == 11  # the object adds no dofs
    assert set(systems) >= {"exploration_controller", "exploration_arm", "truth"}


@pytest.mark.parametrize("override, message", [
    ("exploration.controller.min_width=0.010",
     "object.min_width = 3.7 mm is below the fingers' minimum width"),
    ("exploration.object.max_width=0.040", "wider than object.max_width = 40 mm"),
    ("exploration.explored_length=0.4", "must keep the domes on the object"),
    ("exploration.object.thickness=0.015", "object.thickness must exceed"),
    ("exploration.arm_speed=0", "'exploration.arm_speed' must be a number within (0,"),
    ("exploration.p_AG_FG_start=[0.2, 0.25, 0.4]", "out of the arm's reach"),
])
def test_bad_settings_fail_before_simulating(tmp_path, capsys, override, message):
    out = tmp_path / "run"
    assert main(["run", "exploration", "--out", str(out), "--quiet",
                 "--set", override]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_run_checks_duration_and_scene_object():
    scenario = _scenario()
    scenario.duration_s = 10.0
    with pytest.raises(ScenarioError, match="'duration_s' = 10.0 s is too short"):
        exploration.check_scenario(scenario)
    scenario = _scenario("scene.object=wood_block")
    with pytest.raises(ScenarioError, match="scene.object must be ''"):
        exploration.check_scenario(scenario)


def test_short_run_writes_its_run_directory(tmp_path):
    """10 mm of slide through the CLI: the files, the keys, the contour on a slope, the
    measured finger positions (FK of the logged joint angles) against the plant's."""
    out = tmp_path / "exploration"
    length = 0.010
    duration = exploration.required_duration_s(
        _scenario(f"exploration.explored_length={length}").exploration)
    assert main(["run", "exploration", "--out", str(out), "--quiet",
                 "--set", f"exploration.explored_length={length}",
                 "--set", f"duration_s={duration}"]) == 0
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["contour_rms_error_mm"] <= CONTOUR_RMS_LIMIT_MM
    assert metrics["explored_length_mm"] > 8.5
    _assert_forces_regulated(metrics)
    assert metrics["real_time_factor"] > 0
    for name in ("finger_x_and_normal_forces.png", "contour_vs_profile.png"):
        assert (out / "figures" / name).stat().st_size > 0
    signals = dict(np.load(out / "signals.npz"))
    scenario = load_scenario(out / "scenario.yaml")
    finger = finger_signals(signals, scenario)
    s = truth_slices()
    truth = signals["truth"]
    for k in (1, 2):
        x_FG = truth[:, s[f"p_AG_S{k}"]][:, 1] - truth[:, s["p_AG_FG"]][:, 1]
        np.testing.assert_allclose(finger["x_FG"][:, k - 1], x_FG, atol=1e-5)


def _assert_forces_regulated(metrics):
    """The controller keeps the measured force in its band; the true force follows it as
    closely as the sensor's calibration allows (a sensor matter: only bounded here)."""
    assert all(share > 0.75 for share in metrics["share_in_band_measured"])
    assert all(0.0 < F <= 2 * F2 for F in metrics["peak_true_normal_force_N"])


def _assert_full_period_contour(scenario):
    metrics = run_experiment("exploration", scenario, progress=False).metrics
    profile = scenario.exploration.object.profile()
    assert metrics["explored_length_mm"] >= profile.period * 1e3
    assert metrics["contour_rms_error_mm"] <= CONTOUR_RMS_LIMIT_MM
    _assert_forces_regulated(metrics)


@pytest.mark.slow
def test_default_profile_contour_over_one_full_period():
    """142.5 mm from near the first wide part, past the narrow one, to the middle wide
    part (about 300 s simulated; 52 s wall alone, 71 s beside other runs, hence slow)."""
    period = SinusoidProfile().period
    _assert_full_period_contour(
        _scenario(f"exploration.explored_length={period + 0.0025}"))


def test_other_profile_contour_over_one_full_period():
    """A 60 mm period, 14-22 mm wide (about 130 s simulated)."""
    _assert_full_period_contour(_scenario(
        "exploration.object.length=0.150", "exploration.object.periods=2.5",
        "exploration.object.min_width=0.014", "exploration.object.max_width=0.022",
        "exploration.explored_length=0.0625"))
