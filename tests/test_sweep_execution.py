"""Sweeps through a real Dask LocalCluster: rows on disk, the same rows whatever the
worker count, resume after a kill, trials that raise, abort, hang or give NaN."""

import json
import shutil
from pathlib import Path

import pandas as pd
import pytest

from tactile_drake.sweep.execution import (ROWS_FILE, TABLE_FILE, SweepDirectoryError,
                                         read_rows, run_sweep)
from tactile_drake.sweep.spec import SweepSpecError, load_spec
from tactile_drake.sweep.trial import TIMING_COLUMNS

FAULTS = Path(__file__).resolve().parent / "sweep_faults.py"

SPEC = """
experiment: transfer
trials: 3
seed: 11
overrides: ["duration_s=1.0"]
parameters:
  scene.object: !Choice {values: [paper_box, wood_block]}
  scene.object_yaw_deg: !Uniform {min: -15, max: 15}
variants:
  paper: []
  a_slippery: ["fingertip.friction=0.6"]  # sorts first: the order must be the file's
"""


def spec_file(tmp_path, text=SPEC):
    path = tmp_path / "spec.yaml"
    path.write_text(text)
    return path


def comparable(table):
    return table.drop(columns=[c for c in TIMING_COLUMNS if c in table]).reset_index(
        drop=True)


@pytest.fixture(scope="module")
def two_worker_sweep(tmp_path_factory):
    root = tmp_path_factory.mktemp("sweep")
    spec = load_spec(spec_file(root))
    table = run_sweep(spec, root / "out", workers=2, progress=False)
    return spec, root, table


def test_a_sweep_writes_one_row_per_trial_and_variant(two_worker_sweep):
    spec, root, table = two_worker_sweep
    out = root / "out"
    assert len(table) == 6 and set(table["variant"]) == {"paper", "a_slippery"}
    assert (table["cause"] != "error").all(), table["error"].tolist()
    assert len(read_rows(out)) == 6
    assert pd.read_parquet(out / TABLE_FILE).shape == table.shape
    summary = json.loads((out / "summary.json").read_text())
    assert summary["variants"]["paper"]["trials"] == 3
    assert "a_slippery vs paper" in summary["paired"]
    assert "Wilson" in (out / "report.md").read_text()
    assert table["worker"].nunique() == 2  # both workers took trials


def test_the_rows_do_not_depend_on_the_worker_count(two_worker_sweep, tmp_path):
    spec, _, table = two_worker_sweep
    one = run_sweep(spec, tmp_path / "one", workers=1, progress=False)
    pd.testing.assert_frame_equal(comparable(one), comparable(table))


def test_resume_runs_only_the_missing_trials(two_worker_sweep, tmp_path):
    spec, root, table = two_worker_sweep
    out = tmp_path / "killed"
    shutil.copytree(root / "out", out)
    lines = (out / ROWS_FILE).read_text().splitlines()
    # As a kill leaves it: two rows on disk and a torn third.
    (out / ROWS_FILE).write_text("\n".join(lines[:2]) + "\n" + lines[2][:40])
    (out / TABLE_FILE).unlink()
    kept = [json.loads(line) for line in lines[:2]]
    resumed = run_sweep(spec, out, workers=1, resume=True, progress=False)
    assert len(resumed) == 6
    pd.testing.assert_frame_equal(comparable(resumed), comparable(table))
    again = {(r["trial"], r["variant"]): r["wall_time_s"] for r in read_rows(out)}
    assert all(again[(r["trial"], r["variant"])] == r["wall_time_s"] for r in kept)


def test_resume_refuses_a_changed_spec(two_worker_sweep):
    spec, root, _ = two_worker_sweep
    changed = load_spec(spec_file(root / "out", SPEC.replace("seed: 11", "seed: 12")))
    with pytest.raises(SweepSpecError, match="spec differs"):
        run_sweep(changed, root / "out", resume=True, progress=False)


def test_a_new_sweep_refuses_a_used_directory(two_worker_sweep):
    spec, root, _ = two_worker_sweep
    with pytest.raises(SweepDirectoryError, match="not empty; pass --resume"):
        run_sweep(spec, root / "out", progress=False)


def test_failing_trials_are_recorded_and_the_sweep_goes_on(tmp_path):
    """Every fault becomes an error row, and only the trial itself is timed: the 1 s
    timeout is shorter than a trial process's start-up (Python, pydrake and a plugin
    that takes 1.5 s to import), paid again after the abort and the hang by the trials
    that follow them on the one worker."""
    slow_import = tmp_path / "slow_import.py"
    slow_import.write_text("import time\ntime.sleep(1.5)\n")
    spec = load_spec(spec_file(tmp_path, f"""
experiment: faults
plugins: ["{FAULTS}", "{slow_import}"]
trials: 1
trial_timeout_s: 1
variants:
  ok: [random_seed=0]
  raises: [random_seed=1]
  aborts: [random_seed=2]
  hangs: [random_seed=3]
  nan: [random_seed=4]
  slow: [random_seed=5]
"""))
    table = run_sweep(spec, tmp_path / "out", workers=1, progress=False)
    assert len(table) == 6
    for _, row in table.iterrows():
        if row["variant"] in ("ok", "slow"):
            assert row["success"] and pd.isna(row["cause"]), row["error"]
    for variant, message in (("raises", "RuntimeError: this trial raises"),
                             ("aborts", "trial process died (signal 6)"),
                             ("hangs", "timeout: still running after 1 s"),
                             ("nan", "non-finite metrics: value")):
        rows = table[table["variant"] == variant]
        assert (rows["cause"] == "error").all()
        assert all(message in error for error in rows["error"]), rows["error"].tolist()


def test_the_command_line_runs_a_sweep_and_analyze_rebuilds_its_report(tmp_path, capsys):
    from tactile_drake.app.cli import main
    spec = spec_file(tmp_path, SPEC.replace("trials: 3", "trials: 1"))
    out = tmp_path / "cli"
    assert main(["sweep", str(spec), "--out", str(out), "--workers", "1", "--quiet",
                 "--set", "parameters.scene.object_yaw_deg.max=0"]) == 0
    table = pd.read_parquet(out / TABLE_FILE)
    assert len(table) == 2 and (table["param.scene.object_yaw_deg"] <= 0).all()
    assert "Made with:" in (out / "report.md").read_text()
    (out / "report.md").unlink()
    assert main(["analyze", str(out)]) == 0
    assert "re-analysed sweep" in capsys.readouterr().out
    assert (out / "report.md").is_file()
    assert main(["sweep", str(spec), "--out", str(out), "--quiet"]) == 2  # not empty


def test_analyze_keeps_the_spec_files_variant_order(two_worker_sweep, tmp_path):
    from tactile_drake.sweep.execution import reanalyze_sweep
    _, root, _ = two_worker_sweep
    out = tmp_path / "again"
    shutil.copytree(root / "out", out)
    (out / ROWS_FILE).unlink()  # as committed: the table without the row log
    summary = reanalyze_sweep(out)
    assert summary["rows"] == 6
    assert list(summary["variants"]) == ["paper", "a_slippery"]
    assert list(summary["paired"]) == ["a_slippery vs paper"]
