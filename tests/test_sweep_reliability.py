"""The sweep and every writer used as a hostile user would: targets that are not regular
files, files renamed into place only when whole, one writer per directory, resumes that
check what they resume, damaged row logs and tables, bad input (exit 2 and one line),
bounds, Ctrl-C, and the cluster on loopback or over TLS. Sweep directories are made here
without a cluster (the 'faults' experiment of sweep_faults.py runs in microseconds);
the tests that need Dask say so."""

import datetime
import ipaddress
import json
import os
import signal
import socket
import stat
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import dask
import pandas as pd
import pytest

from tactile_drake.app.cli import main
from tactile_drake.errors import RunDirectoryError
from tactile_drake.experiments import run_directory
from tactile_drake.experiments.run_directory import (save_figure, write_atomically,
                                                     write_file, writer_lock)
from tactile_drake.sweep import execution, spec as spec_module
from tactile_drake.sweep.execution import (META_FILE, ROWS_FILE, TABLE_FILE,
                                           SweepDirectoryError, prepare_directory,
                                           read_row_log, run_sweep, write_results)
from tactile_drake.sweep.report import write_report
from tactile_drake.sweep.spec import SweepSpecError, load_plugins, load_spec
from tactile_drake.sweep.trial import run_trial

ROOT = Path(__file__).resolve().parent.parent
FAULTS = Path(__file__).resolve().parent / "sweep_faults.py"
DOCS_SWEEPS = ROOT / "docs" / "sweeps"

FAULT_SPEC = f"""
experiment: faults
plugins: ["{FAULTS}"]
trials: 3
seed: 4
parameters:
  scene.object: !Choice {{values: [paper_box, wood_block]}}
variants:
  ok: [random_seed=0]
  wood: ["random_seed=0", "scene.object=wood_block"]
"""


def write(path, text):
    path.write_text(text)
    return path


def make_sweep(tmp_path, text=FAULT_SPEC, name="sweep"):
    """A finished sweep directory, its trials run in this process (no cluster)."""
    spec = load_spec(write(tmp_path / f"{name}.yaml", text))
    load_plugins(spec)
    out = tmp_path / name
    prepare_directory(spec, out, resume=False, command="made by the test")
    with open(out / ROWS_FILE, "a") as rows:
        for i in range(spec.trials):
            for variant in spec.variants:
                rows.write(json.dumps(run_trial(spec, i, variant)) + "\n")
    write_results(out, spec)
    return spec, out


def one_line_error(capsys, *parts):
    err = capsys.readouterr().err.strip()
    assert "Traceback" not in err and err.count("\n") == 0, err
    assert err.startswith("tactile-drake: error: "), err
    for part in parts:
        assert part in err, err
    return err


def snapshot(directory):
    return {p.relative_to(directory): p.read_bytes() for p in sorted(directory.rglob("*"))
            if p.is_file()}


def strict_json(path):
    def refuse(constant):
        raise ValueError(f"{path} holds {constant}")
    return json.loads(Path(path).read_text(), parse_constant=refuse)


# --- targets that are not regular files --------------------------------------------------

def special_file(tmp_path, kind):
    if kind == "device":
        return Path("/dev/null")
    path = tmp_path / f"{kind}.out"
    if kind == "fifo":
        os.mkfifo(path)
    else:
        server = socket.socket(socket.AF_UNIX)
        server.bind(str(path))
        server.close()
    return path


KIND_WORDS = {"device": "a character device", "fifo": "a FIFO", "socket": "a socket"}


@pytest.mark.parametrize("kind", sorted(KIND_WORDS))
def test_every_writer_refuses_a_target_that_is_not_a_regular_file(tmp_path, capsys, kind):
    target = special_file(tmp_path, kind)
    mode = os.lstat(target).st_mode
    assert main(["run", "demo", "--quiet", "--out", str(tmp_path / "run"),
                 "--html", str(target)]) == 2
    one_line_error(capsys, str(target), KIND_WORDS[kind])
    assert main(["calibrate", "--out", str(target)]) == 2
    one_line_error(capsys, str(target), KIND_WORDS[kind])
    for write_it in (lambda: write_file(target, "x", "summary"),
                     lambda: write_atomically(target, lambda tmp: tmp.write_text("x"),
                                              "trial table")):
        with pytest.raises(RunDirectoryError, match=KIND_WORDS[kind]):
            write_it()
    assert os.lstat(target).st_mode == mode  # still what it was
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize("kind", ["fifo", "socket"])
def test_a_sweep_file_that_is_not_a_regular_file_is_refused(tmp_path, capsys, kind):
    _, out = make_sweep(tmp_path)
    (out / "summary.json").unlink()
    target = special_file(tmp_path, kind)
    target.rename(out / "summary.json")
    assert main(["analyze", str(out)]) == 2
    one_line_error(capsys, "summary.json", KIND_WORDS[kind])
    assert not stat.S_ISREG(os.lstat(out / "summary.json").st_mode)
    assert main(["sweep", str(tmp_path / "sweep.yaml"), "--out", str(out), "--resume",
                 "--quiet"]) == 2
    one_line_error(capsys, "summary.json", KIND_WORDS[kind])
    fifo = special_file(tmp_path, "fifo")
    assert main(["sweep", str(tmp_path / "sweep.yaml"), "--out", str(fifo), "--quiet"]) == 2
    one_line_error(capsys, str(fifo), "not a directory")


# --- whole files or none --------------------------------------------------------------

def test_a_write_that_fails_leaves_the_old_file_and_no_temporary(tmp_path):
    target = write(tmp_path / "trials.parquet", "the good table")

    def half(tmp):
        tmp.write_text("half a tab")
        raise OSError(28, "No space left on device")
    with pytest.raises(RunDirectoryError, match="cannot write trial table .*trials.parquet"
                                                 ".*No space left"):
        write_atomically(target, half, "trial table")
    assert target.read_text() == "the good table"
    assert [p.name for p in tmp_path.iterdir()] == ["trials.parquet"]


def _under_file_size_limit(code, limit_bytes=4096):
    """Run `code` in a child whose files may not grow past `limit_bytes` (ulimit -f)."""
    prologue = (f"import resource, sys; resource.setrlimit(resource.RLIMIT_FSIZE, "
                f"({limit_bytes}, {limit_bytes})); sys.argv = ['tactile-drake']\n")
    return subprocess.run([sys.executable, "-c", prologue + textwrap.dedent(code)],
                          capture_output=True, text=True, timeout=120,
                          env={**os.environ, "PYTHONPATH": str(ROOT)})


def test_a_full_file_size_limit_leaves_the_table_and_names_it(tmp_path):
    _, out = make_sweep(tmp_path, FAULT_SPEC.replace("trials: 3", "trials: 60"))
    assert (out / TABLE_FILE).stat().st_size > 4096
    before = snapshot(out)
    (out / TABLE_FILE).unlink()  # analyze rebuilds it from the row log, past the limit
    result = _under_file_size_limit(f"""
        from tactile_drake.app.cli import main
        sys.exit(main(["analyze", {str(out)!r}]))""")
    assert result.returncode == 2, result.stderr
    assert f"cannot write trial table '{out / TABLE_FILE}'" in result.stderr
    assert "File too large" in result.stderr
    assert result.stderr.strip().count("\n") == 0
    del before[Path(TABLE_FILE)]
    assert snapshot(out) == before  # nothing else touched, no temporary left


def test_analyze_under_a_file_size_limit_keeps_a_run_figure_whole(tmp_path):
    out = tmp_path / "run"
    assert main(["run", "demo", "--quiet", "--out", str(out), "--set", "duration_s=0.3"]) == 0
    figure = out / "figures" / "squeeze_demo.png"
    assert figure.stat().st_size > 4096
    good = figure.read_bytes()
    result = _under_file_size_limit(f"""
        from tactile_drake.app.cli import main
        sys.exit(main(["analyze", {str(out)!r}]))""")
    assert result.returncode == 2, result.stderr
    assert "squeeze_demo.png" in result.stderr and "File too large" in result.stderr
    assert figure.read_bytes() == good
    assert sorted(p.name for p in figure.parent.iterdir()) == ["squeeze_demo.png"]


def test_save_figure_writes_the_figure_it_is_given(tmp_path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots()
    ax.plot([0, 1], [1, 0])
    path = save_figure(fig, tmp_path / "f.png")
    plt.close(fig)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert [p.name for p in tmp_path.iterdir()] == ["f.png"]


# --- one writer per directory -------------------------------------------------------------

def _hold_lock(directory, what):
    """A child process holding `directory`'s writer lock until killed."""
    holder = subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(f"""
            import sys, time
            from tactile_drake.experiments.run_directory import writer_lock
            with writer_lock({str(directory)!r}, {what!r}):
                print("held", flush=True)
                time.sleep(120)""")],
        stdout=subprocess.PIPE, text=True, env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert holder.stdout.readline().strip() == "held"
    return holder


def test_a_second_writer_is_refused_naming_the_first(tmp_path, capsys):
    _, out = make_sweep(tmp_path)
    before = snapshot(out)
    holder = _hold_lock(out, "sweep directory")
    try:
        for argv in (["analyze", str(out)],
                     ["sweep", str(tmp_path / "sweep.yaml"), "--out", str(out), "--resume",
                      "--quiet"]):
            assert main(argv) == 2
            one_line_error(capsys, f"is being written by process {holder.pid}")
        run = tmp_path / "run"
        holder_run = _hold_lock(run, "run directory")
        try:
            assert main(["run", "demo", "--quiet", "--out", str(run), "--overwrite"]) == 2
            one_line_error(capsys, f"'{run}' is being written by process {holder_run.pid}")
        finally:
            holder_run.kill()
            holder_run.wait()
    finally:
        holder.kill()
        holder.wait()
    assert snapshot(out) == before
    # A killed writer's lock is free at once: its file is taken over, then removed.
    lock = run_directory.lock_file_of(out)
    assert lock.is_file()
    assert main(["analyze", str(out)]) == 0
    assert not lock.exists()


def test_the_lock_is_refused_when_its_file_is_not_ours(tmp_path):
    directory = tmp_path / "run"
    lock = run_directory.lock_file_of(directory)
    lock.write_text("my notes\n")
    with pytest.raises(RunDirectoryError, match="not written by tactile-drake"):
        with writer_lock(directory):
            pass
    assert lock.read_text() == "my notes\n"
    lock.unlink()
    lock.symlink_to(tmp_path / "elsewhere")
    with pytest.raises(RunDirectoryError, match="symbolic link"):
        with writer_lock(directory):
            pass
    assert not (tmp_path / "elsewhere").exists()


def test_overwrite_never_takes_a_directory_named_like_a_run_file(tmp_path, capsys):
    out = tmp_path / "X"
    (out / "signals.npz").mkdir(parents=True)
    write(out / "signals.npz" / "precious.txt", "P")
    write(out / "metrics.json", "{}")
    assert main(["run", "demo", "--quiet", "--out", str(out), "--overwrite"]) == 2
    one_line_error(capsys, "is not a run directory")
    assert (out / "signals.npz" / "precious.txt").read_text() == "P"
    (out / "signals.npz" / "precious.txt").unlink()
    (out / "signals.npz").rmdir()
    (out / "signals.npz").symlink_to(tmp_path / "elsewhere.npz")
    assert not run_directory.is_run_directory(out)


# --- resume compares everything a row depends on -----------------------------------------

def _started(tmp_path, scenario_text="duration_s: 0.01\n"):
    scenario = write(tmp_path / "base.yaml", scenario_text)
    plugin = write(tmp_path / "faults_copy.py", FAULTS.read_text())
    text = f"""
experiment: faults
scenario_file: base.yaml
plugins: ["{plugin}"]
trials: 2
variants:
  ok: [random_seed=0]
"""
    spec_path = write(tmp_path / "spec.yaml", text)
    out = tmp_path / "out"
    prepare_directory(load_spec(spec_path), out, resume=False)
    return spec_path, scenario, plugin, out


@pytest.mark.parametrize("change, message", [
    ("scenario", "the scenario file's contents changed"),
    ("plugin", "the plugin '"),
    ("version", "it was started with tactile-drake"),
    ("spec", "the spec differs"),
])
def test_resume_refuses_a_changed_input(tmp_path, monkeypatch, change, message):
    spec_path, scenario, plugin, out = _started(tmp_path)
    assert prepare_directory(load_spec(spec_path), out, resume=True) == set()
    if change == "scenario":
        write(scenario, "duration_s: 0.004\n")  # same path, other contents
    elif change == "plugin":
        write(plugin, FAULTS.read_text() + "\n# edited\n")
    elif change == "version":
        monkeypatch.setattr(spec_module, "_version", lambda name: "99.0")
    else:
        write(spec_path, spec_path.read_text().replace("trials: 2", "trials: 3"))
    with pytest.raises(SweepSpecError, match=message):
        prepare_directory(load_spec(spec_path), out, resume=True)


def test_resume_refuses_a_directory_that_recorded_no_inputs(tmp_path):
    out = tmp_path / "old"
    import shutil
    shutil.copytree(DOCS_SWEEPS / "offset-limits", out)
    with pytest.raises(SweepDirectoryError, match="did not record its inputs"):
        prepare_directory(load_spec("offset-limits"), out, resume=True)


# --- the row log is the truth only when whole ----------------------------------------------

def test_an_emptied_row_log_does_not_replace_a_good_table(tmp_path, capsys):
    _, out = make_sweep(tmp_path)
    (out / ROWS_FILE).write_text("")
    before = snapshot(out)
    assert main(["analyze", str(out)]) == 2
    one_line_error(capsys, "lacks 6 of the rows", "trials.parquet")
    assert snapshot(out) == before


def test_a_table_without_its_cause_column_and_no_row_log_is_refused(tmp_path, capsys):
    # Found by the damaged-sweep property test: analyze failed with KeyError 'cause'.
    _, out = make_sweep(tmp_path)
    (out / ROWS_FILE).unlink()
    pd.read_parquet(out / TABLE_FILE).drop(columns=["cause"]).to_parquet(
        out / TABLE_FILE, index=False)
    before = snapshot(out)
    assert main(["analyze", str(out)]) == 2
    one_line_error(capsys, "is not a trial table: no column cause")
    assert snapshot(out) == before


@pytest.mark.parametrize("line, message", [
    ("12345", "line 3 is 12345, not a row"),
    ('{"foo": 1}', "line 3 has trial None"),
    ('{"trial": 0, "variant": "nope", "success": true}', "line 3 has variant 'nope'"),
    ('{"trial": 99, "variant": "ok", "success": true}', "line 3 has trial 99"),
    ("", "line 3 is not a JSON row"),
    ("\xff\xfe", "line 3 is not a JSON row"),
    ("repeat", "line 3 repeats trial 0 of variant 'ok' (line 1)"),
])
def test_a_damaged_row_log_is_refused_naming_the_line(tmp_path, capsys, line, message):
    _, out = make_sweep(tmp_path)
    lines = (out / ROWS_FILE).read_text().splitlines()
    lines.insert(2, lines[0] if line == "repeat" else line)
    (out / ROWS_FILE).write_text("\n".join(lines) + "\n")
    before = snapshot(out)
    assert main(["analyze", str(out)]) == 2
    one_line_error(capsys, ROWS_FILE, message)
    assert main(["sweep", str(tmp_path / "sweep.yaml"), "--out", str(out), "--resume",
                 "--quiet"]) == 2
    one_line_error(capsys, message)
    assert snapshot(out) == before


def test_a_torn_last_line_is_refused_by_analyze_and_rerun_by_resume(tmp_path, capsys):
    spec, out = make_sweep(tmp_path)
    lines = (out / ROWS_FILE).read_text().splitlines()
    (out / ROWS_FILE).write_text("\n".join(lines[:-1]) + "\n" + lines[-1][:30])
    (out / TABLE_FILE).unlink()
    assert main(["analyze", str(out)]) == 2
    one_line_error(capsys, "line 6 is cut short", "--resume")
    done = prepare_directory(spec, out, resume=True)
    assert len(done) == 5 and (2, "wood") not in done
    assert (out / ROWS_FILE).read_text() == "\n".join(lines[:-1]) + "\n"


@pytest.mark.parametrize("damage, message", [
    ("truncate table", "is not a readable Parquet table"),
    ("corrupt record", "sweep.json': not valid JSON"),
    ("record a list", "sweep.json' is not a sweep record"),
    ("other variants", "lists variants"),
    ("corrupt spec", "spec.yaml'"),
    ("repeat a table row", "row 1 repeats trial 0 of variant 'ok'"),
])
def test_a_damaged_sweep_directory_is_refused_naming_the_file(tmp_path, capsys, damage,
                                                              message):
    _, out = make_sweep(tmp_path)
    (out / ROWS_FILE).unlink()  # as committed: the table alone
    table = out / TABLE_FILE
    if damage == "truncate table":
        table.write_bytes(table.read_bytes()[:len(table.read_bytes()) // 2])
    elif damage == "corrupt record":
        write(out / META_FILE, '{"variants": ["ok", "wo')
    elif damage == "record a list":
        write(out / META_FILE, "[1, 2]")
    elif damage == "other variants":
        write(out / META_FILE, json.dumps({"variants": ["ok", "paper"]}))
    elif damage == "corrupt spec":
        write(out / "spec.yaml", "trials: [\n")
    else:
        frame = pd.read_parquet(table)
        pd.concat([frame.iloc[:1], frame]).to_parquet(table, index=False)
    before = snapshot(out)
    assert main(["analyze", str(out)]) == 2
    one_line_error(capsys, message)
    assert snapshot(out) == before


def test_the_summary_of_an_empty_or_one_sided_sweep_is_json(tmp_path, capsys):
    spec, out = make_sweep(tmp_path)
    (out / ROWS_FILE).write_text("")
    (out / TABLE_FILE).unlink()
    assert main(["analyze", str(out)]) == 0
    assert strict_json(out / "summary.json")["rows"] == 0
    rows = [run_trial(spec, 0, "ok")]
    summary = write_report(out, pd.DataFrame(rows), spec)  # 'wood' has no rows
    assert summary["variants"]["wood"]["trials"] == 0
    assert strict_json(out / "summary.json")["variants"]["wood"]["rate"] is None


def test_a_metric_whose_type_varies_is_kept_as_text(tmp_path):
    spec, out = make_sweep(tmp_path, FAULT_SPEC.replace(
        '  wood: ["random_seed=0", "scene.object=wood_block"]',
        "  text: [random_seed=6]"))
    table = pd.read_parquet(out / TABLE_FILE)
    values = table.set_index(["trial", "variant"])["metric.value"]
    assert values[(0, "text")] == "text" and values[(0, "ok")] == "1.0"
    assert strict_json(out / "summary.json")["rows"] == 6


# --- what a row records --------------------------------------------------------------------

def test_a_variant_that_overrides_a_drawn_key_records_what_ran(tmp_path):
    spec = load_spec(write(tmp_path / "s.yaml", FAULT_SPEC))
    load_plugins(spec)
    drawn = {i: run_trial(spec, i, "ok")["param.scene.object"] for i in range(3)}
    assert set(drawn.values()) == {"paper_box", "wood_block"}  # seed 4 draws both
    for i in range(3):
        row = run_trial(spec, i, "wood")
        assert row["param.scene.object"] == "wood_block" == row["metric.label"]
        assert run_trial(spec, i, "ok")["metric.label"] == drawn[i]


def test_rerunning_a_trial_replaces_the_signals_its_unwritten_row_left(tmp_path):
    spec = load_spec(write(tmp_path / "s.yaml", FAULT_SPEC))
    load_plugins(spec)
    signals = tmp_path / "signals" / "trial-00000-ok"
    first = run_trial(spec, 0, "ok", signals)
    again = run_trial(spec, 0, "ok", signals)  # as after a kill, on --resume
    assert first["cause"] is None and again["cause"] is None, again["error"]
    assert (signals / "metrics.json").is_file()


# --- bad input: exit 2 and one line ----------------------------------------------------------

PLUGIN_RAISES = "raise RuntimeError('broken plugin')\n"
PLUGIN_DEMO = textwrap.dedent("""
    from tactile_drake.runs.registry import EXPERIMENTS, register
    register(EXPERIMENTS["demo"])
""")


@pytest.mark.parametrize("case, message", [
    ("non-UTF-8 spec", "is not UTF-8 text"),
    ("plugin raises", "'plugins[0]'"),
    ("plugin registers demo", "already registered"),
    ("choice not YAML", "'parameters.scene.object.values[1]'"),
    ("choice python object", "'parameters.scene.object.values[0]'"),
    ("untagged distribution", "'parameters.scene.object_yaw_deg' has no tag"),
    ("variant as text", "'variants.a' must be a list of overrides"),
    ("variant name a path", "variant name '../x'"),
    ("scheduler protocol", "--scheduler 'notaproto://x'"),
    ("workers -1", "--workers must be an integer in 1..256, got -1"),
    ("workers 0", "--workers must be an integer in 1..256, got 0"),
    ("workers 100000", "--workers must be an integer in 1..256"),
    ("trials 1e9", "rows; a sweep runs at most 100000"),
    ("timeout 1e300", "'trial_timeout_s' must be a number of seconds in (0, 86400]"),
])
def test_bad_sweep_input_exits_2_with_one_line(tmp_path, capsys, case, message):
    spec = tmp_path / "spec.yaml"
    text, extra = "variants: {a: []}\n", []
    if case == "non-UTF-8 spec":
        spec.write_bytes(b"trials: 3\n# \xff\xfe\n")
    else:
        if case.startswith("plugin"):
            plugin = write(tmp_path / "p.py", PLUGIN_RAISES if case == "plugin raises"
                           else PLUGIN_DEMO)
            text += f"plugins: ['{plugin}']\n"
        text += {
            "choice not YAML": "parameters:\n  scene.object: !Choice {values: [paper_box, "
                               "'[unclosed']}\n",
            "choice python object": "parameters:\n  scene.object: !Choice {values: ["
                                    "'!!python/object/apply:os.system [\"true\"]']}\n",
            "untagged distribution": "parameters:\n  scene.object_yaw_deg: {min: 0, max: 1}\n",
            "variant as text": "variants: {a: 'fingertip.friction=0.6'}\n",
            "variant name a path": "variants: {'../x': []}\n",
            "trials 1e9": "trials: 1000000000\n",
            "timeout 1e300": "trial_timeout_s: 1e300\n",
        }.get(case, "")
        if case == "variant as text" or case == "variant name a path":
            text = text.replace("variants: {a: []}\n", "")
        write(spec, text)
        extra = {"scheduler protocol": ["--scheduler", "notaproto://x"],
                 "workers -1": ["--workers", "-1"], "workers 0": ["--workers", "0"],
                 "workers 100000": ["--workers", "100000"]}.get(case, [])
    start = time.monotonic()
    assert main(["sweep", str(spec), "--out", str(tmp_path / "out"), "--quiet"]
                + extra) == 2
    one_line_error(capsys, message)
    assert time.monotonic() - start < 20  # refused before anything started
    assert not (tmp_path / "out").exists()


def test_the_committed_sweeps_still_load_and_analyse(tmp_path):
    import shutil
    for committed in sorted(p for p in DOCS_SWEEPS.iterdir() if p.is_dir()):
        out = tmp_path / committed.name
        shutil.copytree(committed, out)
        execution.reanalyze_sweep(out)
        assert strict_json(out / "summary.json") == strict_json(committed / "summary.json")
        assert (out / TABLE_FILE).read_bytes() == (committed / TABLE_FILE).read_bytes()


# --- the cluster (these start Dask) -------------------------------------------------------------

def test_a_cluster_without_workers_is_reported(tmp_path, capsys, monkeypatch):
    from distributed import LocalCluster
    monkeypatch.setattr(execution, "NO_WORKERS_TIMEOUT_S", 1.0)
    write(tmp_path / "spec.yaml", f"experiment: faults\nplugins: ['{FAULTS}']\n"
                                  "trials: 1\nvariants: {a: []}\n")
    with LocalCluster(n_workers=0, processes=False, protocol="tcp", host="127.0.0.1",
                      dashboard_address=None) as cluster:
        start = time.monotonic()
        assert main(["sweep", str(tmp_path / "spec.yaml"), "--out", str(tmp_path / "out"),
                     "--quiet", "--scheduler", cluster.scheduler_address]) == 2
        assert time.monotonic() - start < 15
    one_line_error(capsys, "the cluster has no workers (none joined within 1 s)")


def test_the_local_cluster_listens_on_loopback_without_a_dashboard():
    import urllib.error
    import urllib.request

    import psutil

    def listening(pids):
        return {c.laddr for pid in pids
                for c in psutil.Process(pid).net_connections(kind="inet")
                if c.status == psutil.CONN_LISTEN}

    # What this process listened on before (a Meshcat of an earlier test) is not the
    # cluster's.
    before = listening([os.getpid()])
    client, cluster = execution._client(1, None, None, False)
    try:
        opened = listening([os.getpid(), *client.run(os.getpid).values()]) - before
        assert opened and all(address.ip == "127.0.0.1" for address in opened), opened
        port = cluster.scheduler.http_server.port
        with pytest.raises(urllib.error.HTTPError, match="404"):
            urllib.request.urlopen(f"http://127.0.0.1:{port}/status", timeout=10)
    finally:
        execution._close(client, cluster, quick=False)


@pytest.mark.parametrize("how", ["ctrl-c", "sigkill"])
def test_ctrl_c_stops_a_sweep_in_one_line_within_2_s(tmp_path, how):
    """As a terminal sends it: SIGINT to the whole process group, mid-trial. And a
    SIGKILL of the main process alone: its workers and their trial processes go with it
    (nothing keeps writing into the sweep directory, its lock is free at once)."""
    marker = tmp_path / "hang.pid"
    spec = write(tmp_path / "spec.yaml", f"experiment: faults\nplugins: ['{FAULTS}']\n"
                                         "trials: 1\nvariants: {hangs: [random_seed=3]}\n")
    sweep = subprocess.Popen(
        [sys.executable, "-m", "tactile_drake.app.cli", "sweep", str(spec), "--out",
         str(tmp_path / "out"), "--workers", "1", "--quiet"], stderr=subprocess.PIPE,
        text=True, start_new_session=True,
        env={**os.environ, "PYTHONPATH": str(ROOT), "FAULTS_HANG_MARKER": str(marker)})
    deadline = time.monotonic() + 120
    while not (marker.exists() and marker.read_text()) and time.monotonic() < deadline:
        time.sleep(0.1)
    trial_process = int(marker.read_text())
    start = time.monotonic()
    if how == "ctrl-c":
        os.killpg(sweep.pid, signal.SIGINT)
    else:
        sweep.kill()
    _, err = sweep.communicate(timeout=30)
    took = time.monotonic() - start
    if how == "ctrl-c":
        assert sweep.returncode == 130, err
        assert err.strip() == ("tactile-drake: interrupted; the finished rows are kept in "
                               "the sweep directory; --resume finishes it")
        assert took < 2.0, took
        assert not run_directory.lock_file_of(tmp_path / "out").exists()
    deadline = time.monotonic() + 5
    while psutil_alive(trial_process) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not psutil_alive(trial_process)  # the hung trial's process is gone too
    assert (tmp_path / "out" / META_FILE).is_file()
    with writer_lock(tmp_path / "out", "sweep directory"):
        pass


def psutil_alive(pid):
    import psutil
    try:
        return psutil.Process(pid).status() != psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return False


@pytest.fixture
def tls_cluster(tmp_path):
    """A scheduler and a worker on 127.0.0.1 speaking only TLS, with a self-signed
    certificate made here; yields (address, certificate, key)."""
    from cryptography import x509
    from cryptography.hazmat.primitives import hashes, serialization
    from cryptography.hazmat.primitives.asymmetric import ec
    from cryptography.x509.oid import NameOID
    key = ec.generate_private_key(ec.SECP256R1())
    name = x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, "tactile-drake test")])
    now = datetime.datetime.now(datetime.timezone.utc)
    certificate = (
        x509.CertificateBuilder().subject_name(name).issuer_name(name)
        .public_key(key.public_key()).serial_number(x509.random_serial_number())
        .not_valid_before(now - datetime.timedelta(minutes=5))
        .not_valid_after(now + datetime.timedelta(hours=1))
        .add_extension(x509.SubjectAlternativeName(
            [x509.IPAddress(ipaddress.ip_address("127.0.0.1"))]), critical=False)
        .add_extension(x509.BasicConstraints(ca=True, path_length=None), critical=True)
        .sign(key, hashes.SHA256()))
    cert, key_file = tmp_path / "cert.pem", tmp_path / "key.pem"
    cert.write_bytes(certificate.public_bytes(serialization.Encoding.PEM))
    key_file.write_bytes(key.private_bytes(serialization.Encoding.PEM,
                                           serialization.PrivateFormat.PKCS8,
                                           serialization.NoEncryption()))
    tls = ["--tls-ca-file", str(cert), "--tls-cert", str(cert), "--tls-key", str(key_file)]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    scheduler_file = tmp_path / "scheduler.json"
    processes = [subprocess.Popen(
        [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
         "--port", "0", "--protocol", "tls", "--no-dashboard", "--scheduler-file",
         str(scheduler_file), *tls], env=env, stderr=subprocess.DEVNULL)]
    try:
        deadline = time.monotonic() + 60
        while not scheduler_file.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        time.sleep(0.2)
        address = json.loads(scheduler_file.read_text())["address"]
        processes.append(subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads", "1",
             "--nworkers", "1", "--no-dashboard", "--host", "127.0.0.1", *tls], env=env,
            stderr=subprocess.DEVNULL))
        yield address, cert, key_file
    finally:
        for process in processes:
            process.kill()
            process.wait()


def test_a_sweep_runs_on_a_cluster_over_tls(tmp_path, capsys, tls_cluster):
    address, cert, key = tls_cluster
    spec = write(tmp_path / "spec.yaml", f"experiment: faults\nplugins: ['{FAULTS}']\n"
                                         "trials: 2\nvariants: {a: []}\n")
    out = tmp_path / "out"
    argv = ["sweep", str(spec), "--out", str(out), "--quiet", "--scheduler", address]
    assert main(argv) == 2  # without Dask's TLS configuration
    one_line_error(capsys, "tls:// needs Dask's TLS configuration")
    assert not out.exists()
    with dask.config.set({"distributed.comm.tls.ca-file": str(cert),
                          "distributed.comm.tls.client.cert": str(cert),
                          "distributed.comm.tls.client.key": str(key)}):
        assert main(argv) == 0
    table = pd.read_parquet(out / TABLE_FILE)
    assert len(table) == 2 and table["success"].all()
    assert table["worker"].str.startswith("tls://127.0.0.1:").all()
    from distributed import Client
    with pytest.raises(OSError):  # nothing but TLS gets in
        Client(address.replace("tls://", "tcp://"), timeout=3)


def test_unwritten_rows_rerun_and_overrides_and_text_metrics_reach_the_table(tmp_path):
    """Through a real LocalCluster, with --keep-signals: a trial whose signals were
    published but whose row a kill left unwritten is rerun by --resume, not an error."""
    spec = load_spec(write(tmp_path / "s.yaml", FAULT_SPEC.replace(
        "  wood:", "  text: [random_seed=6]\n  wood:")))
    out = tmp_path / "out"
    table = run_sweep(spec, out, workers=1, keep_signals=True, progress=False)
    assert len(table) == 9 and (table["cause"] != "error").all(), table["error"].tolist()
    wood = table[table["variant"] == "wood"]
    assert (wood["param.scene.object"] == "wood_block").all()
    assert (wood["metric.label"] == "wood_block").all()
    assert set(table[table["variant"] == "text"]["metric.value"]) == {"text"}
    lines = (out / ROWS_FILE).read_text().splitlines()
    lost = json.loads(lines[-1])
    (out / ROWS_FILE).write_text("\n".join(lines[:-1]) + "\n")  # as a SIGKILL leaves it
    signals = out / "signals" / f"trial-{lost['trial']:05d}-{lost['variant']}"
    assert (signals / "metrics.json").is_file()
    resumed = run_sweep(spec, out, workers=1, resume=True, keep_signals=True,
                        progress=False)
    again = resumed.set_index(["trial", "variant"]).loc[(lost["trial"], lost["variant"])]
    assert again["cause"] is None or pd.isna(again["cause"]), again["error"]
    assert len(read_row_log(out, spec)[0]) == 9
