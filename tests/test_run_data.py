"""load_run: a run directory as an object; one clear RunDataError for each way a
directory can be wrong (small handmade directories), and a real short run."""

import json
import subprocess
import sys

import numpy as np
import pytest

import tactile_drake
from tactile_drake.arm import geometry as geo
from tactile_drake.analysis.run_data import RunDataError, load_run
from tactile_drake.app.cli import main
from tactile_drake.experiments.run_directory import write_metrics, write_signals
from tactile_drake.experiments.scenario import Scenario, dump_scenario
from tactile_drake.station.truth_probe import TRUTH_SIZE

T = 4


def handmade_signals():
    t = np.arange(T) * 0.1
    rng = np.random.default_rng(0)
    signals = {"finger1_sensor.measured_forces": rng.normal(size=(T, 41 * 3)),
               "finger1_sensor.displacements": rng.normal(size=(T, 41 * 2)),
               "plant.arm_state": rng.normal(size=(T, 22)),
               "finger_controller.mode": np.arange(T, dtype=float)[:, None],
               "truth": rng.normal(size=(T, TRUTH_SIZE)),
               "push.f_AG": rng.normal(size=(T, 3))}
    signals.update({f"{k}.t": t for k in list(signals)})
    return signals


@pytest.fixture
def run_dir(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "scenario.yaml").write_text(dump_scenario(Scenario()))
    write_metrics(out / "metrics.json", {"experiment": "transfer", "success": True})
    write_signals(out / "signals.npz", handmade_signals())
    return out


def test_a_run_reads_as_an_object(run_dir):
    run = tactile_drake.load_run(run_dir)
    assert run.path == run_dir and run.experiment == "transfer"
    assert isinstance(run.scenario, Scenario) and run.metrics["success"] is True
    assert "truth" in run.names and "truth.t" not in run.names
    assert len(run.elements.theta) == len(run.elements.phi) == 41
    np.testing.assert_array_equal(run.signals["truth"], handmade_signals()["truth"])


def test_signals_are_shaped_as_they_mean(run_dir):
    run, raw = load_run(run_dir), handmade_signals()
    t, F = run.signal("finger1_sensor.measured_forces")
    assert t.shape == (T,) and F.shape == (T, 41, 3)
    assert F[2, 5, 1] == raw["finger1_sensor.measured_forces"][2, 5 * 3 + 1]
    assert run.signal("finger1_sensor.displacements")[1].shape == (T, 41, 2)
    assert run.signal("plant.arm_state")[1].shape == (T, 2, 11)
    assert run.signal("truth")[1].shape == (T, 9, 3)
    assert run.signal("finger_controller.mode")[1].shape == (T,)
    assert run.signal("push.f_AG")[1].shape == (T, 3)
    _, q, v = run.joint("finger2_theta1")
    np.testing.assert_array_equal(q, raw["plant.arm_state"][:, 8])
    np.testing.assert_array_equal(v, raw["plant.arm_state"][:, 19])
    np.testing.assert_array_equal(run.truth.p_AG_O, raw["truth"][:, 9:12])


def test_to_pandas_is_tidy(run_dir):
    run = load_run(run_dir)
    df = run.to_pandas("finger1_sensor.measured_forces")
    assert list(df.columns) == ["time", "element", "component", "theta", "phi", "value"]
    assert len(df) == T * 41 * 3
    row = df[(df.time == 0.2) & (df.element == 7) & (df.component == "z")]
    assert row.value.item() == run.signal("finger1_sensor.measured_forces")[1][2, 7, 2]
    assert row.theta.item() == run.elements.theta[7]
    arm = run.to_pandas("plant.arm_state")
    assert set(arm.joint) == set(geo.ALL_JOINTS) and set(arm.quantity) == {"q", "v"}
    assert list(run.to_pandas("finger_controller.mode").columns) == ["time", "value"]


def test_missing_signal_names_it_and_the_experiment(run_dir):
    run = load_run(run_dir)
    with pytest.raises(RunDataError, match=r"missing signal 'finger2_sensor.G.t'.*'transfer'"):
        run.signal("finger2_sensor.G")
    with pytest.raises(RunDataError, match="unknown joint 'knee'"):
        run.joint("knee")


def test_missing_directory_and_partial_directory(tmp_path, run_dir):
    with pytest.raises(RunDataError, match="does not exist$"):
        load_run(tmp_path / "nothing")
    partial = run_dir.rename(tmp_path / "late.partial")
    with pytest.raises(RunDataError, match="partial run directory"):
        load_run(partial)
    with pytest.raises(RunDataError, match="unfinished run left"):
        load_run(tmp_path / "late")
    (tmp_path / "file").write_text("")
    with pytest.raises(RunDataError, match="not a run directory"):
        load_run(tmp_path / "file")


@pytest.mark.parametrize("name", ["scenario.yaml", "metrics.json", "signals.npz"])
def test_missing_file(run_dir, name):
    (run_dir / name).unlink()
    with pytest.raises(RunDataError, match=f"not a complete run directory: {name} is missing"):
        load_run(run_dir)


@pytest.mark.parametrize("text, message", [("{not json", "not readable as JSON"),
                                           (b"\xff\xfe", "not readable as JSON"),
                                           ("[1, 2]", "not a run's metrics"),
                                           ('{"success": true}', "not a run's metrics")])
def test_corrupt_metrics(run_dir, text, message):
    path = run_dir / "metrics.json"
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    with pytest.raises(RunDataError, match=f"metrics.json: {message}"):
        load_run(run_dir)


def test_corrupt_or_truncated_signals(run_dir):
    path = run_dir / "signals.npz"
    data = path.read_bytes()
    for broken in (data[:len(data) // 2], b"not a zip", data[:30]):
        path.write_bytes(broken)
        with pytest.raises(RunDataError, match="signals.npz: corrupt or truncated"):
            load_run(run_dir)
    # A member whose compressed bytes are damaged (the zip's directory intact).
    middle = len(data) // 3
    path.write_bytes(data[:middle] + bytes(b ^ 0xFF for b in data[middle:middle + 64])
                     + data[middle + 64:])
    with pytest.raises(RunDataError, match="signals.npz: corrupt or truncated"):
        load_run(run_dir)


def test_signal_without_its_times(run_dir):
    signals = handmade_signals()
    del signals["truth.t"]
    write_signals(run_dir / "signals.npz", signals)
    with pytest.raises(RunDataError, match="signal 'truth' has no sample times 'truth.t'"):
        load_run(run_dir)


def test_invalid_scenario(run_dir):
    (run_dir / "scenario.yaml").write_text("duration_s: -1.0\n")
    with pytest.raises(RunDataError, match="scenario.yaml: invalid scenario: .*duration_s"):
        load_run(run_dir)
    (run_dir / "scenario.yaml").write_text("no_such_field: 1\n")
    with pytest.raises(RunDataError, match="scenario.yaml: invalid scenario"):
        load_run(run_dir)


def test_a_real_short_run(tmp_path):
    out = tmp_path / "demo"
    assert main(["run", "demo", "--out", str(out), "--quiet", "--set", "duration_s=0.5"]) == 0
    run = load_run(out)
    assert run.experiment == "demo" and run.scenario.duration_s == 0.5
    assert run.metrics == json.loads((out / "metrics.json").read_text())
    t, state = run.signal("object_state")
    assert state.shape == (len(t), 13) and t[-1] == pytest.approx(0.5)
    assert run.to_pandas("object_state").shape == (len(t) * 13, 3)
    with pytest.raises(RunDataError, match="missing signal 'truth'.*'demo' run"):
        run.truth


def test_import_tactile_drake_stays_light():
    code = ("import sys, tactile_drake; tactile_drake.load_run; "
            "print(int('pydrake' in sys.modules))")
    light = subprocess.run([sys.executable, "-c", code.replace(" tactile_drake.load_run;", "")],
                           capture_output=True, text=True, check=True)
    loaded = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            check=True)
    assert (light.stdout.strip(), loaded.stdout.strip()) == ("0", "1")
