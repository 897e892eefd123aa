"""Bad input never loses data, never runs a whole simulation to fail at the end, and ends
in one line naming what is wrong (exit 2): the cases of issue 10, one test each.

Most run a stand-in experiment (registered as 'demo' for the test) whose simulation
records that it ran, so "checked before simulating" is asserted, not assumed."""

import dataclasses as dc
import errno
import json
from pathlib import Path

import numpy as np
import pytest

from tactile_drake.experiments.runner import ENDED_BY_CAP, RunTiming
from tactile_drake.runs import registry
from tactile_drake.experiments import run_directory
from tactile_drake.app.cli import TRACEBACK_VARIABLE, main
from tactile_drake.errors import RunDirectoryError
from tactile_drake.experiments.field_ranges import missing_entries
from tactile_drake.experiments.scenario import Scenario
from tactile_drake.experiments.run_directory import PARTIAL_SUFFIX, STAGING_MARKER


@pytest.fixture
def stand_in(monkeypatch):
    """'demo' replaced by an experiment that simulates nothing; .calls counts runs."""
    calls = []

    def simulate(scenario, meshcat, progress):
        calls.append(scenario)
        return {"x": np.zeros(3), "x.t": np.arange(3.0)}, RunTiming(2.0, 0.01, ENDED_BY_CAP)

    fake = dc.replace(registry.EXPERIMENTS["demo"], simulate=simulate,
                      analyze=lambda signals, scenario: {"n": len(signals["x"])},
                      figures=lambda signals, scenario, figures_dir: None)
    monkeypatch.setitem(registry._EXPERIMENTS, "demo", fake)
    return calls


def _one_line_error(capsys, *parts):
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "Traceback" not in err, err
    assert err.startswith("tactile-drake: error: "), err
    for part in parts:
        assert part in err, err
    return err


def _run(out, *extra):
    return main(["run", "demo", "--quiet", "--out", str(out), *extra])


# --- data loss ---------------------------------------------------------------------------

def test_a_partial_directory_the_tool_did_not_make_is_kept(tmp_path, capsys, stand_in):
    partial = tmp_path / ("mydata" + PARTIAL_SUFFIX)
    partial.mkdir()
    (partial / "notes.txt").write_text("x")
    assert _run(tmp_path / "mydata") == 2
    _one_line_error(capsys, str(partial), "not made by tactile-drake")
    assert (partial / "notes.txt").read_text() == "x" and not stand_in


def test_a_partial_directory_the_tool_made_is_replaced(tmp_path, stand_in):
    partial = tmp_path / ("run" + PARTIAL_SUFFIX)
    partial.mkdir()
    (partial / STAGING_MARKER).write_text("")
    assert _run(tmp_path / "run") == 0
    assert not partial.exists() and (tmp_path / "run" / "metrics.json").is_file()
    assert not (tmp_path / "run" / STAGING_MARKER).exists()


def test_overwrite_replaces_only_a_run_directory(tmp_path, capsys, stand_in):
    other = tmp_path / "other"
    (other / "old-run").mkdir(parents=True)
    (other / "notes.txt").write_text("keep me")
    assert _run(other, "--overwrite") == 2
    _one_line_error(capsys, str(other), "not a run directory")
    assert (other / "notes.txt").read_text() == "keep me" and not stand_in
    # A run directory is replaced; one a user added a file to is not.
    run = tmp_path / "run"
    assert _run(run) == 0 and _run(run, "--overwrite") == 0
    (run / "figures" / "my-notes.txt").write_text("mine")
    assert _run(run, "--overwrite") == 2
    assert (run / "figures" / "my-notes.txt").is_file()


@pytest.mark.parametrize("target", ["", ".", "..", "inner/..", "/", "~", "cwd", "parent"])
def test_paths_naming_no_directory_of_their_own_are_refused(tmp_path, capsys, monkeypatch,
                                                            stand_in, target):
    work = tmp_path / "x"
    (work / "inner").mkdir(parents=True)
    (work / "notes.txt").write_text("keep")
    monkeypatch.chdir(work)
    path = {"~": str(Path.home()), "cwd": str(work), "parent": str(tmp_path)}.get(
        target, target)
    assert _run(path, "--overwrite") == 2
    _one_line_error(capsys, "run directory")
    assert (work / "notes.txt").read_text() == "keep" and not stand_in


def test_a_symlinked_run_directory_is_refused(tmp_path, capsys, stand_in):
    real = tmp_path / "real"
    real.mkdir()
    (real / "notes.txt").write_text("keep")
    (tmp_path / "link").symlink_to(real)
    assert _run(tmp_path / "link", "--overwrite") == 2
    _one_line_error(capsys, "symbolic link", str(real))
    assert (real / "notes.txt").is_file() and not stand_in


# --- late failures: checked before simulating ---------------------------------------------

@pytest.mark.parametrize("make_out, message", [
    (lambda tmp: tmp / "afile" / "run", "is not a directory"),
    (lambda tmp: Path("/dev/null/run"), "'/dev/null' is not a directory"),
    (lambda tmp: Path("/proc/no-such/run"), "cannot write in"),
    (lambda tmp: tmp / "afile", "exists and is not a directory"),
])
def test_an_unwritable_run_directory_fails_before_simulating(tmp_path, capsys, stand_in,
                                                             make_out, message):
    (tmp_path / "afile").write_text("")
    assert _run(make_out(tmp_path), "--overwrite") == 2
    _one_line_error(capsys, message)
    assert not stand_in


@pytest.mark.parametrize("html, message", [
    ("missing/replay.html", "does not exist"), (".", "is a directory"),
    ("afile/replay.html", "is not a directory")])
def test_an_unwritable_replay_fails_before_simulating(tmp_path, capsys, stand_in, html,
                                                      message):
    (tmp_path / "afile").write_text("")
    assert _run(tmp_path / "run", "--html", str(tmp_path / html)) == 2
    _one_line_error(capsys, message)
    assert not stand_in and not (tmp_path / "run").exists()


def test_reproduce_into_a_file_fails_before_running(tmp_path, capsys, stand_in):
    (tmp_path / "afile").write_text("")
    assert main(["reproduce", "--quiet", "--out", str(tmp_path / "afile")]) == 2
    _one_line_error(capsys, "is not a directory")
    assert not stand_in


def test_calibrate_into_dev_null_fails_before_calibrating(capsys, monkeypatch):
    from tactile_drake.sensor import calibration
    monkeypatch.setattr(calibration, "run_calibration",
                        lambda **kw: pytest.fail("calibrated before checking --out"))
    assert main(["calibrate", "--out", "/dev/null/x.json"]) == 2
    _one_line_error(capsys, "/dev/null")


def test_an_os_error_while_writing_leaves_nothing_that_looks_finished(tmp_path, capsys,
                                                                     stand_in, monkeypatch):
    def full_disk(path, signals):
        raise OSError(errno.ENOSPC, "No space left on device", str(path))
    monkeypatch.setattr("tactile_drake.experiments.runner.write_signals", full_disk)
    out = tmp_path / "run"
    assert _run(out) == 2
    _one_line_error(capsys, str(out), "No space left on device")
    assert list(tmp_path.iterdir()) == []


def test_an_os_error_writing_the_replay_names_it(tmp_path, monkeypatch):
    def read_only(path, text):
        raise OSError(errno.EROFS, "Read-only file system")
    monkeypatch.setattr(Path, "write_text", read_only)
    with pytest.raises(RunDirectoryError, match="cannot write replay file .*Read-only"):
        run_directory.write_file(tmp_path / "r.html", "x", "replay file")
    assert list(tmp_path.iterdir()) == []


# --- numbers -------------------------------------------------------------------------------

@pytest.mark.parametrize("override, field", [
    ("plant_config.time_step=1e300", "'plant_config.time_step' must be a number within"),
    ("fingertip.friction=.inf", "'fingertip.friction'"),
    ("scene.object_position_mm=[.nan,-200]", "'scene.object_position_mm[0]'"),
    ("scene.object_position_mm=[1e300,-200]", "'scene.object_position_mm[0]'"),
    ("scene.object_yaw_deg=.nan", "'scene.object_yaw_deg'"),
    ("plant_config.stiction_tolerance=0", "'plant_config.stiction_tolerance'"),
    ("simulator_config.max_step_size=-1", "'simulator_config.max_step_size'"),
    ("simulator_config.integration_scheme=bogus",
     "'simulator_config.integration_scheme' must be one of 'bogacki_shampine3'"),
    # Drake's CENIC takes only a continuous plant, which the station refuses.
    ("simulator_config.integration_scheme=cenic",
     "'simulator_config.integration_scheme' must be one of"),
    ("simulator_config.accuracy=.nan", "'simulator_config.accuracy'"),
    ("stiffness.velocity_ratios=[.nan,1,1]", "'stiffness.velocity_ratios[0]'"),
    ("random_seed=-1", "'random_seed' must be an integer within [0, 4294967295]"),
    ("sensor.period=.inf", "'sensor.period' must be a number within [0.005, 1] s"),
    ("finger_controller.max_force=.inf", "'finger_controller.max_force'"),
    ("arm_trajectory.fast_speed=.inf", "'arm_trajectory.fast_speed'"),
    ("finger_controller.initial_fingertip_x_FG=[0.01]",
     "'finger_controller.initial_fingertip_x_FG' must be a list of 2 values"),
    ("weight_change.pours=[[1, 60], [2, .nan]]", "'weight_change.pours[1][1]'"),
    ("sensor.optics={fov_mm: .inf}", "'sensor.optics.fov_mm'"),
])
def test_numbers_out_of_range_name_the_field_and_range(capsys, stand_in, override, field):
    assert main(["run", "demo", "--quiet", "--set", override, "--out", "unused"]) == 2
    _one_line_error(capsys, field)
    assert not stand_in


def test_every_scenario_field_has_a_range():
    """A new numeric, list or string field of the scenario needs a range: declared
    beside its default (tactile_drake/ranges.py), or for a Drake struct in a table."""
    missing = missing_entries(Scenario)
    assert not missing, f"fields without a range: {', '.join(missing)}"


# --- files that are not what they claim ------------------------------------------------------

def test_scenario_files_that_are_not_scenarios(tmp_path, capsys, stand_in):
    (tmp_path / "binary.yaml").write_bytes(b"\xff\xfe\x00\x81")
    (tmp_path / "dup.yaml").write_text("duration_s: 1\nduration_s: 2\n")
    for scenario, message in [("binary.yaml", "is not UTF-8"), (".", "is a directory"),
                              ("dup.yaml", "duplicate key 'duration_s' (line 2")]:
        assert _run(tmp_path / "r", "--scenario", str(tmp_path / scenario)) == 2
        _one_line_error(capsys, message)
    assert main(["run", "demo", "--set", f"sensor.calibration_file={tmp_path}",
                 "--out", str(tmp_path / "r")]) == 2
    _one_line_error(capsys, "'sensor'", "is a directory")
    assert _run(tmp_path / "r", "--object", "") == 2
    _one_line_error(capsys, "--object must name an object")
    assert not stand_in


@pytest.fixture(scope="module")
def demo_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo") / "run"
    assert main(["run", "demo", "--quiet", "--out", str(out), "--set", "duration_s=0.3"]) == 0
    return out


def _damage(run, kind):
    signals = run / "signals.npz"
    if kind == "truncated":
        signals.write_bytes(signals.read_bytes()[:200])
    elif kind == "empty":
        signals.write_bytes(b"")
    elif kind == "random":
        signals.write_bytes(np.random.default_rng(0).bytes(4000))
    elif kind == "metrics":
        (run / "metrics.json").write_text("{not json")
    elif kind == "missing signal":
        data = dict(np.load(signals))
        del data["object_state"], data["object_state.t"]
        np.savez(signals, **data)
    elif kind == "another experiment":
        metrics = json.loads((run / "metrics.json").read_text())
        (run / "metrics.json").write_text(json.dumps({**metrics, "experiment": "transfer"}))
    elif kind == "wrong shape":
        data = dict(np.load(signals))
        np.savez(signals, **{**data, "object_state": np.zeros((len(data["object_state.t"]), 1))})
    return run


@pytest.mark.parametrize("kind, message", [
    ("truncated", "signals.npz: corrupt or truncated"),
    ("empty", "signals.npz: corrupt or truncated"),
    ("random", "signals.npz: corrupt or truncated"),
    ("metrics", "metrics.json: not readable as JSON"),
    ("missing signal", "missing signal 'object_state'"),
    ("another experiment", "missing signal"),
    ("wrong shape", "signals.npz: the signals do not fit a 'demo' run"),
    ("partial", "is a partial run directory"),
])
def test_analyze_refuses_a_damaged_run_in_one_line(tmp_path, capsys, demo_run, kind, message):
    import shutil
    run = tmp_path / ("run" + (PARTIAL_SUFFIX if kind == "partial" else ""))
    shutil.copytree(demo_run, run)
    assert main(["analyze", str(_damage(run, kind))]) == 2
    _one_line_error(capsys, message)


# --- exit codes and bugs ------------------------------------------------------------------

def test_help_documents_the_exit_codes(capsys):
    with pytest.raises(SystemExit):
        main(["--help"])
    out = capsys.readouterr().out
    assert "0 done" in out and "2 bad input" in out and "130 interrupted" in out
    assert TRACEBACK_VARIABLE in out


def test_a_bug_says_it_is_one_and_hides_the_traceback(tmp_path, capsys, monkeypatch,
                                                     stand_in):
    def broken(scenario, meshcat, progress):
        return 1 / 0
    monkeypatch.setitem(registry._EXPERIMENTS, "demo",
                        dc.replace(registry.EXPERIMENTS["demo"], simulate=broken))
    assert _run(tmp_path / "r") == 1
    err = capsys.readouterr().err.strip()
    assert "a bug in tactile-drake" in err and "ZeroDivisionError" in err
    assert "Traceback" not in err and err.count("\n") == 0
    monkeypatch.setenv(TRACEBACK_VARIABLE, "1")
    assert _run(tmp_path / "r") == 1
    assert "Traceback" in capsys.readouterr().err
