import json

import numpy as np
import pytest
import pydrake.geometry

from tactile_drake.errors import RunDirectoryError, ScenarioError, UnknownExperimentError
from tactile_drake.experiments.scenario import load_scenario
from tactile_drake.runs.registry import (EXPERIMENTS, Experiment, _start_meshcat,
                                         get_experiment, reanalyze, register, run_experiment)
from tactile_drake.app.reproduce import Claim, Run, reproduce


def _demo(duration_s=0.5):
    return load_scenario(overrides=[f"duration_s={duration_s}", "scene.object=wood_block"],
                         defaults=get_experiment("demo").default_scenario())


@pytest.fixture
def no_meshcat(monkeypatch):
    """Starting a Meshcat fails the test: whatever is checked must be checked before it."""
    def start(*args):
        raise AssertionError("Meshcat started before the checks")
    monkeypatch.setattr(pydrake.geometry, "StartMeshcat", start)
    monkeypatch.setattr(pydrake.geometry, "Meshcat", start)


def test_a_replay_alone_records_into_a_meshcat_listening_on_loopback_only(tmp_path):
    import psutil

    def listening():
        return {c.laddr for c in psutil.Process().net_connections(kind="inet")
                if c.status == psutil.CONN_LISTEN}

    before = listening()
    meshcat = _start_meshcat(None, tmp_path / "replay.html")
    opened = listening() - before
    assert opened and {address.ip for address in opened} <= {"127.0.0.1", "::1"}, opened
    del meshcat


def test_the_registry_holds_every_experiment_as_a_record():
    assert list(EXPERIMENTS) == ["transfer", "stiffness", "weight-change", "push",
                                 "exploration", "demo"]
    assert all(isinstance(e, Experiment) and e.name == name
               for name, e in EXPERIMENTS.items())
    with pytest.raises(TypeError):
        EXPERIMENTS["other"] = EXPERIMENTS["demo"]  # read-only: use register()
    with pytest.raises(ValueError, match="already registered"):
        register(EXPERIMENTS["demo"])
    with pytest.raises(UnknownExperimentError, match="unknown experiment 'nonsense'; "
                                                     "valid: demo, exploration"):
        get_experiment("nonsense")


def test_run_without_out_dir_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = run_experiment("demo", _demo(), progress=False)
    assert list(tmp_path.iterdir()) == []
    assert result.out_dir is None and result.html is None
    assert result.metrics["experiment"] == "demo"
    assert result.metrics["object"] == "wood_block"
    assert result.metrics["sim_time_s"] == 0.5 and result.metrics["real_time_factor"] > 0
    assert result.metrics["ended_by"] == "duration_s"
    assert result.signals["object_state"].shape[0] == result.signals["object_state.t"].size


def test_run_with_out_dir_writes_the_run_directory_it_returns(tmp_path):
    result = run_experiment("demo", _demo(), tmp_path / "run", progress=False)
    assert result.out_dir == tmp_path / "run"
    assert json.loads((tmp_path / "run" / "metrics.json").read_text()) == result.metrics
    with np.load(tmp_path / "run" / "signals.npz") as saved:
        assert set(saved.files) == set(result.signals)


def test_every_check_runs_before_meshcat_starts(tmp_path, no_meshcat):
    (tmp_path / "taken").mkdir()
    with pytest.raises(RunDirectoryError, match="exists; pass --overwrite"):
        run_experiment("demo", _demo(), tmp_path / "taken", meshcat=True)
    with pytest.raises(RunDirectoryError, match="folder .* does not exist"):
        run_experiment("demo", _demo(), tmp_path / "run", html=tmp_path / "no" / "r.html")
    push = load_scenario(overrides=["push.where=edge", "push.edge_point_O_mm=[0, 0, 25]"],
                         defaults=get_experiment("push").default_scenario())
    with pytest.raises(ScenarioError, match="is off the wood_block"):
        run_experiment("push", push, tmp_path / "push", meshcat=True)
    # A scenario changed after loading is validated again.
    scenario = _demo()
    scenario.plant_config.time_step = 0.0
    with pytest.raises(ScenarioError, match="'plant_config.time_step'"):
        run_experiment("demo", scenario, meshcat=True)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["taken"]


def test_reanalyze_recomputes_metrics_and_keeps_the_timing(tmp_path):
    out = tmp_path / "run"
    recorded = run_experiment("demo", _demo(), out, progress=False).metrics
    (out / "metrics.json").write_text(json.dumps({**recorded, "object_lift_mm": -1.0}))
    (out / "figures" / "squeeze_demo.png").unlink()
    assert reanalyze(out) == recorded
    assert json.loads((out / "metrics.json").read_text()) == recorded
    assert (out / "figures" / "squeeze_demo.png").is_file()
    (out / "metrics.json").write_text(json.dumps({**recorded, "experiment": "juggling"}))
    with pytest.raises(RunDirectoryError, match="unknown experiment 'juggling'"):
        reanalyze(out)
    (out / "signals.npz").unlink()
    with pytest.raises(RunDirectoryError, match="signals.npz is missing"):
        reanalyze(out)


def test_reproduce_raises_the_real_error_before_running_anything(tmp_path, capsys):
    good = Run("demo-ok", "demo", ("duration_s=0.5",), "smoke", (Claim("x", (), bool),))
    bad = Run("demo-bad", "demo", ("scene.object=rubber_duck",), "smoke", ())
    with pytest.raises(ScenarioError, match="'scene.object' must be a catalogue name"):
        reproduce(tmp_path, progress=False, runs=[good, bad])
    assert list(tmp_path.iterdir()) == []
