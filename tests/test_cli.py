import json

import numpy as np
import pytest

from tactile_drake.app.cli import main
from tactile_drake.runs.registry import EXPERIMENTS
from tactile_drake.experiments.run_directory import PARTIAL_SUFFIX, staged_run_directory


def test_help_lists_commands(capsys):
    with pytest.raises(SystemExit) as e:
        main(["--help"])
    assert e.value.code == 0
    out = capsys.readouterr().out
    assert "run" in out and "models" in out


def test_models_reports_joints_and_hydroelastic_geometries(capsys):
    assert main(["models"]) == 0
    out = capsys.readouterr().out
    assert "model 'arm': 12 bodies, 11 positions, 11 actuated dofs" in out
    assert "finger2_theta3" in out
    assert "arm::finger1_link3/dome" in out and "compliant hydroelastic" in out


def test_demo_run_writes_a_complete_run_directory(tmp_path, capsys):
    out = tmp_path / "demo"
    assert main(["run", "demo", "--out", str(out), "--quiet",
                 "--set", "scene.object=wood_block"]) == 0
    assert {p.name for p in out.iterdir()} == {"scenario.yaml", "signals.npz",
                                               "metrics.json", "figures"}
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["object"] == "wood_block"
    assert metrics["object_lift_mm"] > 30  # the scripted lift is 35 mm
    assert metrics["max_point_contacts_per_fingertip"] == [0, 0]
    assert metrics["real_time_factor"] > 0
    signals = np.load(out / "signals.npz")
    assert signals["object_state"].shape[0] == signals["object_state.t"].shape[0]
    assert (out / "figures" / "squeeze_demo.png").stat().st_size > 0
    assert "object: wood_block" in (out / "scenario.yaml").read_text()
    # An existing run directory is refused without --overwrite, before simulating.
    assert main(["run", "demo", "--out", str(out), "--quiet"]) == 2
    assert "exists; pass --overwrite" in capsys.readouterr().err


@pytest.mark.parametrize("argv, message", [
    (["run", "demo", "--set", "scene.object=rubber_duck"], "'scene.object' must be a catalogue name"),
    (["run", "demo", "--set", "plant_config.time_step=0"], "'plant_config.time_step'"),
    (["run", "demo", "--set", "scene.objekt=x"], "unknown scenario key 'scene.objekt'"),
    (["run", "nonsense"], "unknown experiment 'nonsense'"),
    (["run", "demo", "--scenario", "missing.yaml"], "'missing.yaml' does not exist"),
    (["run", "demo", "--html", "no_such_folder/replay.html"],
     "folder 'no_such_folder' does not exist"),
    (["run", "push", "--set", "push.hold_s=10"], "after the run"),
])
def test_bad_input_fails_early_with_a_clear_message(tmp_path, capsys, argv, message):
    assert main(argv + ["--out", str(tmp_path / "r")]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "r").exists()


def test_reproduce_refuses_a_worker_count_below_one(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["reproduce", "--workers", "0", "--out", str(tmp_path / "r")])
    assert exit_info.value.code == 2
    assert "--workers: must be an integer >= 1, got '0'" in capsys.readouterr().err
    assert not (tmp_path / "r").exists()


def test_interrupted_run_leaves_no_directory(tmp_path):
    out = tmp_path / "run"
    with pytest.raises(KeyboardInterrupt):
        with staged_run_directory(out) as staging:
            (staging / "metrics.json").write_text("{}")
            raise KeyboardInterrupt
    assert not out.exists()
    assert not out.with_name(out.name + PARTIAL_SUFFIX).exists()


def test_analyze_recomputes_metrics_and_figures_from_signals(tmp_path, capsys):
    out = tmp_path / "demo"
    assert main(["run", "demo", "--out", str(out), "--quiet",
                 "--set", "duration_s=4.0"]) == 0
    before = json.loads((out / "metrics.json").read_text())
    (out / "figures" / "squeeze_demo.png").unlink()
    (out / "metrics.json").write_text(json.dumps({**before, "object_lift_mm": -1.0}))
    assert main(["analyze", str(out)]) == 0
    assert "changed: object_lift_mm" in capsys.readouterr().out
    assert json.loads((out / "metrics.json").read_text()) == before
    assert (out / "figures" / "squeeze_demo.png").is_file()
    assert main(["analyze", str(tmp_path / "nothing")]) == 2


def test_run_help_names_every_experiment(capsys):
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    out = capsys.readouterr().out
    assert all(name in out for name in EXPERIMENTS)


def test_html_replay_is_a_self_contained_page(tmp_path):
    html = tmp_path / "replay.html"
    assert main(["run", "demo", "--out", str(tmp_path / "run"), "--quiet",
                 "--set", "duration_s=0.5", "--html", str(html)]) == 0
    text = html.read_text()
    assert text.lstrip().lower().startswith("<!doctype html") or "<html" in text[:200]
    assert len(text) > 100_000  # the scene and its animation are inlined


def test_calibrate_writes_a_file_the_sensor_then_loads(tmp_path, capsys):
    path = tmp_path / "calibration.json"
    assert main(["calibrate", "--out", str(path), "--set",
                 "sensor.optics={read_noise_sigma: 0.4}"]) == 0
    assert path.is_file()
    from tactile_drake.experiments.scenario import load_scenario
    scenario = load_scenario(overrides=[f"sensor.calibration_file={path}",
                                        "sensor.optics={read_noise_sigma: 0.4}"])
    assert scenario.sensor.load_calibration(scenario.sensor.make_layout(),
                                            scenario.sensor.make_optics())
    # The packaged calibration is for other optics: refused, naming what differs.
    assert main(["run", "demo", "--out", str(tmp_path / "r"),
                 "--set", "sensor.optics={read_noise_sigma: 0.4}"]) == 2
    assert "read_noise_sigma" in capsys.readouterr().err
