"""Run a sweep on Dask distributed: a LocalCluster of single-threaded worker processes
(one per core) on 127.0.0.1 by default, or an existing cluster by its scheduler's
address (tcp://, or tls:// with Dask's TLS configuration).

A sweep directory holds spec.yaml, sweep.json (the command, the variants and the inputs
its rows depend on), trials.jsonl (the row log), trials.parquet, summary.json, report.md
and figures/ (and signals/ with --keep-signals). One process writes it at a time (its
writer lock). Every finished row is appended to trials.jsonl (flushed and synced) before
the next is reported, so a killed sweep loses at most the trials in flight; `resume`
reruns the pairs without a row (also those whose trial finished but whose row a crash
left unwritten) and refuses a directory started with other inputs. The row log is the
source of truth only when whole: a line that is not a row of this sweep, a row given
twice, or a log that lacks rows the table holds is refused, naming it. At the end the
rows go to trials.parquet, and summary.json and report.md are written from them, each
renamed into place only when whole.

Bounds: --workers 1..MAX_WORKERS; a cluster without workers is reported after
NO_WORKERS_TIMEOUT_S; a trial's own bounds are the spec's (trial_timeout_s) and the
trial process's start-up bound (isolation.STARTUP_TIMEOUT_S).
"""

import contextlib
import functools
import importlib.util
import json
import logging
import numbers
import os
import reprlib
import signal
import socket
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

from tactile_drake.errors import RunDirectoryError
from tactile_drake.experiments.run_directory import (refuse_unless_regular_file,
                                                     refuse_unsafe_path, write_atomically,
                                                     write_file, writer_lock)
from tactile_drake.sweep.spec import (SweepSpecError, dump_spec, load_spec_text,
                                      spec_inputs)

ROWS_FILE = "trials.jsonl"
TABLE_FILE = "trials.parquet"
SPEC_FILE = "spec.yaml"
META_FILE = "sweep.json"
SIGNALS_DIR = "signals"
WHAT = "sweep directory"
MAX_WORKERS = 256
NO_WORKERS_TIMEOUT_S = 30.0  # a cluster without a worker this long is reported
CONNECT_TIMEOUT_S = 10.0  # to reach an existing scheduler
_POLL_S = 1.0
SCHEDULER_SCHEMES = ("tcp", "tls")

_trial_process = None  # one per worker process, reused across its trials


class SweepDirectoryError(RunDirectoryError):
    """A sweep directory cannot be written or read as asked; the message names the file
    (and line)."""


@functools.lru_cache(maxsize=4)
def _spec_of(text):
    return load_spec_text(text)


def run_trial_task(spec_text, index, variant, signals_dir):
    """The Dask task: the trial in this worker's trial process, with the worker's name.
    The spec travels as its YAML text (Drake's distribution types do not pickle)."""
    global _trial_process
    from tactile_drake.sweep.isolation import TrialProcess
    if _trial_process is None:
        _trial_process = TrialProcess()
    row = _trial_process.run(_spec_of(spec_text), index, variant, signals_dir)
    try:
        from distributed import get_worker
        row["worker"] = get_worker().address
    except ValueError:  # not on a Dask worker (called directly)
        row["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    return row


# --- rows: the row log and the table --------------------------------------------------------

def _row_problem(trial, variant, success, spec):
    """What makes (trial, variant, success) no row of this sweep, or None."""
    if isinstance(trial, (bool, np.bool_)) or not isinstance(trial, numbers.Integral) \
            or not 0 <= trial < spec.trials:
        return f"has trial {reprlib.repr(trial)}, not one of 0..{spec.trials - 1}"
    if not isinstance(variant, str) or variant not in spec.variants:
        return (f"has variant {reprlib.repr(variant)}, not one of "
                f"{', '.join(spec.variants)}")
    if not isinstance(success, (bool, np.bool_)):
        return f"has success {reprlib.repr(success)}, not true or false"
    return None


def read_row_log(out_dir, spec):
    """(rows, torn): the rows of trials.jsonl and the number of its last line when a kill
    cut that line short (else None). Any other line that is not a row of this sweep, or
    repeats a (trial, variant) pair, is a SweepDirectoryError naming the line."""
    path = Path(out_dir) / ROWS_FILE
    refuse_unless_regular_file(path, "row log")
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        return [], None
    except OSError as e:
        raise SweepDirectoryError(f"cannot read row log '{path}': {e.strerror or e}") \
            from None
    lines = data.split(b"\n")
    tail = lines.pop()  # what follows the last newline: nothing when the log is whole
    rows, seen = [], {}

    def parse(raw, number):
        try:
            row = json.loads(raw.decode("utf-8"))
        except (UnicodeDecodeError, ValueError):
            return None, f"'{path}' line {number} is not a JSON row"
        if not isinstance(row, dict):
            return None, f"'{path}' line {number} is {reprlib.repr(row)}, not a row"
        problem = _row_problem(row.get("trial"), row.get("variant"), row.get("success"),
                               spec)
        return row, problem and f"'{path}' line {number} {problem}"

    for number, raw in enumerate(lines, 1):
        row, problem = parse(raw, number)
        if problem:
            raise SweepDirectoryError(problem + "; the row log is damaged: restore it or "
                                      "remove the line")
        pair = (row["trial"], row["variant"])
        if pair in seen:
            raise SweepDirectoryError(f"'{path}' line {number} repeats trial {pair[0]} of "
                                      f"variant '{pair[1]}' (line {seen[pair]}); the row "
                                      "log is damaged: remove one of them")
        seen[pair] = number
        rows.append(row)
    if not tail:
        return rows, None
    row, problem = parse(tail, len(lines) + 1)
    if problem or (row["trial"], row["variant"]) in seen:
        return rows, len(lines) + 1
    return rows + [row], None  # whole but for its newline


def _table(rows):
    """The rows as a DataFrame sorted by trial and variant; a column Parquet cannot hold
    as it is (a plugin metric that is a number in one trial and text in another) is
    kept as text."""
    import pyarrow as pa
    table = pd.DataFrame(rows)
    if table.empty:  # the columns every row has, so that the table reads back
        return pd.DataFrame({"trial": pd.Series(dtype="int64"),
                             "variant": pd.Series(dtype=object),
                             "success": pd.Series(dtype=bool),
                             "cause": pd.Series(dtype=object),
                             "error": pd.Series(dtype=object)})
    for column in table.columns[table.dtypes == object]:
        try:
            pa.array(table[column], from_pandas=True)
        except (pa.ArrowException, OverflowError, TypeError, ValueError):
            table[column] = table[column].map(
                lambda v: None if v is None or (isinstance(v, float) and np.isnan(v))
                else str(v))
    return table.sort_values(["trial", "variant"], kind="stable").reset_index(drop=True)


def _write_table(out_dir, table):
    write_atomically(Path(out_dir) / TABLE_FILE,
                     lambda tmp: table.to_parquet(tmp, index=False), "trial table")


def _read_parquet(path):
    import pyarrow as pa
    refuse_unless_regular_file(path, "trial table")
    try:
        return pd.read_parquet(path)
    except (OSError, ValueError, pa.ArrowException) as e:
        reason = " ".join(str(e).split())[:120]
        raise SweepDirectoryError(f"'{path}' is not a readable Parquet table ({reason}); "
                                  "rebuild it from trials.jsonl or rerun the sweep") \
            from None


def read_table(out_dir, spec):
    """trials.parquet, checked to hold rows of this sweep, each pair once."""
    path = Path(out_dir) / TABLE_FILE
    table = _read_parquet(path)
    missing = [c for c in ("trial", "variant", "success", "cause") if c not in table]
    if missing:
        raise SweepDirectoryError(f"'{path}' is not a trial table: no column "
                                  f"{', '.join(missing)}")
    for i, values in enumerate(zip(table["trial"], table["variant"], table["success"])):
        problem = _row_problem(*values, spec)
        if problem:
            raise SweepDirectoryError(f"'{path}' row {i} {problem}")
    repeated = table.duplicated(["trial", "variant"])
    if repeated.any():
        i = int(np.argmax(repeated.to_numpy()))
        raise SweepDirectoryError(f"'{path}' row {i} repeats trial {table['trial'][i]} of "
                                  f"variant '{table['variant'][i]}'")
    return table


def read_rows(out_dir):
    """The rows of a sweep directory's row log (its own spec.yaml says which are rows)."""
    return read_row_log(out_dir, read_sweep_directory(out_dir)[0])[0]


def _append_row(handle, row, path):
    try:
        handle.write(json.dumps(row) + "\n")
        handle.flush()
        os.fsync(handle.fileno())
    except OSError as e:
        raise SweepDirectoryError(f"cannot write row log '{path}': {e.strerror or e}; the "
                                  "rows before this one are kept (--resume continues)") \
            from None


# --- the sweep directory --------------------------------------------------------------------

OUTPUT_FILES = (SPEC_FILE, META_FILE, ROWS_FILE, TABLE_FILE, "summary.json", "report.md")


def _refuse_odd_files(out_dir):
    """Refuse a sweep directory whose files are not regular files (a FIFO would block
    the read, a device or a link would be replaced) or whose figures/ is no folder."""
    from tactile_drake.sweep.report import refuse_odd_figures_folder
    for name in OUTPUT_FILES:
        refuse_unless_regular_file(Path(out_dir) / name, WHAT + " file")
    refuse_odd_figures_folder(out_dir)


def read_sweep_directory(out_dir):
    """(spec, meta) of a sweep directory, from its spec.yaml and sweep.json; either one
    damaged is a SweepDirectoryError (or SweepSpecError) naming it."""
    out_dir = Path(out_dir)
    meta_path, spec_path = out_dir / META_FILE, out_dir / SPEC_FILE
    _refuse_odd_files(out_dir)
    try:
        meta = json.loads(meta_path.read_bytes().decode("utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as e:
        reason = getattr(e, "strerror", None) or "not valid JSON"
        raise SweepDirectoryError(f"'{meta_path}': {reason}; not a readable sweep "
                                  "record") from None
    variants = meta.get("variants") if isinstance(meta, dict) else None
    if not (isinstance(variants, list) and variants
            and all(isinstance(v, str) for v in variants)):
        raise SweepDirectoryError(f"'{meta_path}' is not a sweep record (no list of "
                                  "variants)")
    try:
        text = spec_path.read_bytes().decode("utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise SweepDirectoryError(f"'{spec_path}': {getattr(e, 'strerror', None) or e}") \
            from None
    spec = load_spec_text(text, f"'{spec_path}'")
    if sorted(variants) != sorted(spec.variants):
        raise SweepDirectoryError(f"'{meta_path}' lists variants {variants}, '{spec_path}' "
                                  f"{spec.variant_names()}")
    if not (isinstance(spec.trials, int) and spec.trials >= 1):
        raise SweepDirectoryError(f"'{spec_path}': 'trials' is {spec.trials}")
    return spec, meta


def _changed_input(old, new, out_dir):
    """A sentence naming the first input that differs, or None."""
    if old.get("spec") != new["spec"]:
        return (f"the spec differs from the one '{out_dir}' was started with (see "
                f"{Path(out_dir) / SPEC_FILE})")
    if old.get("scenario_file") != new["scenario_file"]:
        return "the scenario file's contents changed since the sweep started"
    for plugin, digest in new["plugins"].items():
        if old.get("plugins", {}).get(plugin) != digest:
            return f"the plugin '{plugin}' changed since the sweep started"
    for package in ("tactile_drake", "drake"):
        if old.get(package) != new[package]:
            return (f"it was started with {package.replace('_', '-')} "
                    f"{old.get(package)}, this is {new[package]}")
    return None


def prepare_directory(spec, out_dir, resume, command=""):
    """Check the sweep directory and create it (unless `resume`); return the pairs done.
    Runs under the directory's writer lock."""
    done = check_directory(spec, out_dir, resume)
    if not resume:
        create_directory(spec, out_dir, command)
    return done


def check_directory(spec, out_dir, resume):
    """Refuse a sweep directory that cannot be started (or, with `resume`, continued:
    its inputs, its files); return the pairs done. A row log cut short by a kill is
    rewritten without its torn line (that trial reruns)."""
    out_dir = Path(out_dir)
    refuse_unsafe_path(out_dir, WHAT)
    if out_dir.exists() and not out_dir.is_dir():
        raise SweepDirectoryError(f"{WHAT} '{out_dir}' exists and is not a directory")
    inputs = spec_inputs(spec)
    if resume:
        if not (out_dir / META_FILE).is_file():
            raise SweepDirectoryError(f"--resume: '{out_dir}' is not a sweep directory "
                                      f"({META_FILE} is missing)")
        _, meta = read_sweep_directory(out_dir)
        if not isinstance(meta.get("inputs"), dict):
            raise SweepDirectoryError(f"--resume: '{out_dir}' was started by an older "
                                      "tactile-drake that did not record its inputs; run "
                                      "the sweep into another --out")
        changed = _changed_input(meta["inputs"], inputs, out_dir)
        if changed:
            raise SweepSpecError(f"--resume: {changed}; run it into another --out")
        if not (out_dir / ROWS_FILE).exists() and (out_dir / TABLE_FILE).exists():
            raise SweepDirectoryError(f"--resume: '{out_dir}' has a trial table but no row "
                                      f"log ({ROWS_FILE}) to continue")
        rows, torn = read_row_log(out_dir, spec)
        if torn:  # a kill mid-write: its trial reruns, the next row starts a line
            write_file(out_dir / ROWS_FILE, "".join(json.dumps(r) + "\n" for r in rows),
                       "row log")
        return {(r["trial"], r["variant"]) for r in rows}
    if out_dir.exists() and any(out_dir.iterdir()):
        raise SweepDirectoryError(f"{WHAT} '{out_dir}' exists and is not empty; pass "
                                  "--resume to finish it or choose another --out")
    return set()


def create_directory(spec, out_dir, command):
    """A new sweep directory with its spec.yaml and sweep.json."""
    out_dir = Path(out_dir)
    inputs = spec_inputs(spec)
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise SweepDirectoryError(f"cannot create {WHAT} '{out_dir}': "
                                  f"{e.strerror or e}") from None
    write_file(out_dir / SPEC_FILE, dump_spec(spec), "sweep spec")
    # The variants' order is the spec file's (the first is the paired comparisons'
    # reference); spec.yaml, dumped by Drake, lists mappings sorted.
    write_file(out_dir / META_FILE, json.dumps(
        {"command": command, "experiment": spec.experiment,
         "variants": spec.variant_names(), "inputs": inputs}, indent=2) + "\n",
        "sweep record")


def is_sweep_directory(path):
    return (Path(path) / META_FILE).is_file()


# --- the cluster ----------------------------------------------------------------------------

def check_workers(workers):
    if workers is not None and not (isinstance(workers, int) and
                                    1 <= workers <= MAX_WORKERS):
        raise SweepSpecError(f"--workers must be an integer in 1..{MAX_WORKERS}, got "
                             f"{workers!r}")


def check_scheduler_address(address):
    """The scheduler's address as Dask reads it; refused unless tcp:// or tls:// with a
    host and port."""
    scheme, sep, location = address.strip().rpartition("://")
    scheme = scheme if sep else "tcp"
    host, colon, port = location.rpartition(":")
    if scheme not in SCHEDULER_SCHEMES or not (host and colon and port.isdigit()):
        raise SweepSpecError(f"--scheduler '{address}': expected tcp://HOST:PORT or "
                             "tls://HOST:PORT")
    return f"{scheme}://{location}"


def _security(address):
    """Dask's security configuration for a tls:// scheduler (distributed.comm.tls.*)."""
    if not address.startswith("tls://"):
        host = address.removeprefix("tcp://").rpartition(":")[0].strip("[]")
        if host not in ("127.0.0.1", "localhost", "::1"):
            print(f"tactile-drake: warning: {address} is plain tcp://: anyone who can reach "
                  "the scheduler may run code on its workers; use tls:// (see "
                  "docs/sweep-reliability.md)", file=sys.stderr)
        return None
    from distributed.security import Security
    security = Security()
    if not (security.tls_ca_file and security.tls_client_cert):
        raise SweepSpecError(
            f"--scheduler {address}: tls:// needs Dask's TLS configuration: "
            "distributed.comm.tls.ca-file, .client.cert and .client.key (e.g. "
            "DASK_DISTRIBUTED__COMM__TLS__CA_FILE=ca.pem; see docs/sweep-reliability.md)")
    return security


def _client(workers, scheduler, security, dashboard):
    """(client, cluster or None): a client of the scheduler (its `security` for tls://)
    or of a new local cluster."""
    from distributed import Client, LocalCluster

    from tactile_drake.sweep.interrupts import IgnoreInterrupts
    if scheduler:
        address = check_scheduler_address(scheduler)
        try:
            client = Client(address, security=security, timeout=CONNECT_TIMEOUT_S)
        except (OSError, TimeoutError) as e:
            raise SweepSpecError(f"--scheduler {address}: cannot connect within "
                                 f"{CONNECT_TIMEOUT_S:g} s ({' '.join(str(e).split())[:160]})"
                                 ) from None
        try:
            client.wait_for_workers(1, timeout=NO_WORKERS_TIMEOUT_S)
        except TimeoutError:
            client.close()
            raise SweepSpecError(f"--scheduler {address}: the cluster has no workers (none "
                                 f"joined within {NO_WORKERS_TIMEOUT_S:g} s); start some "
                                 f"with `dask worker {address}`") from None
        return client, None
    # Everything on loopback; the dashboard only when asked for.
    cluster = LocalCluster(n_workers=workers or os.cpu_count(), threads_per_worker=1,
                           processes=True, host="127.0.0.1",
                           dashboard_address="127.0.0.1:0",
                           scheduler_kwargs={"dashboard": bool(dashboard)},
                           silence_logs=logging.ERROR, plugins={IgnoreInterrupts()})
    if dashboard:
        print(f"dashboard: {cluster.dashboard_link}", file=sys.stderr)
    return Client(cluster), cluster


def _close(client, cluster, quick):
    """Close the client and the local cluster; `quick` after Ctrl-C: at once and
    silently (the workers and their trial processes are killed)."""
    if quick:
        logging.getLogger("distributed").setLevel(logging.CRITICAL)
    with contextlib.suppress(Exception):
        client.close(timeout=1 if quick else None)
    if cluster is not None:
        if quick:
            for worker in list(cluster.workers.values()):
                with contextlib.suppress(Exception):
                    os.kill(worker.process.process.pid, signal.SIGKILL)
        with contextlib.suppress(Exception):
            cluster.close(timeout=1 if quick else None)


# --- running --------------------------------------------------------------------------------

def _signals_dir(out_dir, index, variant, keep_signals):
    return str(out_dir / SIGNALS_DIR / f"trial-{index:05d}-{variant}") if keep_signals \
        else None


def _run_pairs(client, spec, out_dir, pending, keep_signals, record):
    """Run the pending (trial, variant) pairs, a few per worker thread in flight at a
    time, calling `record(row)` as each finishes. A cluster without workers for
    NO_WORKERS_TIMEOUT_S stops the sweep."""
    from tactile_drake.sweep.trial import error_row
    from distributed import wait
    spec_text = dump_spec(spec)
    queue, in_flight, idle_since = list(reversed(pending)), {}, None
    while queue or in_flight:
        threads = sum(client.nthreads().values())
        while queue and len(in_flight) < 2 * max(1, threads):
            index, variant = queue.pop()
            future = client.submit(run_trial_task, spec_text, index, variant,
                                   _signals_dir(out_dir, index, variant, keep_signals),
                                   pure=False)
            in_flight[future] = (index, variant)
        try:
            done = wait(list(in_flight), timeout=_POLL_S, return_when="FIRST_COMPLETED").done
        except TimeoutError:
            done = ()
        if threads:
            idle_since = None
        elif idle_since is None:
            idle_since = time.monotonic()
        elif time.monotonic() - idle_since > NO_WORKERS_TIMEOUT_S:
            raise SweepDirectoryError(
                f"the cluster has had no workers for {NO_WORKERS_TIMEOUT_S:g} s; the "
                f"finished rows are in '{out_dir / ROWS_FILE}': start workers and --resume")
        for future in done:
            index, variant = in_flight.pop(future)
            if future.status == "finished":
                record(future.result())
            else:  # the task itself failed on its worker (e.g. the worker was killed)
                try:
                    error = future.exception()
                except Exception as e:  # cancelled by the scheduler
                    error = e
                record(error_row(spec, index, variant, f"the sweep worker failed: "
                                 f"{type(error).__name__}: {error}"))


def run_sweep(spec, out_dir, workers=None, scheduler=None, resume=False,
              keep_signals=False, progress=True, command="", dashboard=False):
    """Run every (trial, variant) pair not yet done; return the trial table. Everything
    that can be checked is, before the cluster starts; the directory is created once the
    cluster is there."""
    check_workers(workers)
    security = _security(check_scheduler_address(scheduler)) if scheduler else None
    out_dir = Path(out_dir)
    refuse_unsafe_path(out_dir, WHAT)
    with writer_lock(out_dir, WHAT):
        done = check_directory(spec, out_dir, resume)
        pending = [(i, v) for i in range(spec.trials) for v in spec.variants
                   if (i, v) not in done]
        client = cluster = None
        interrupted = True
        try:
            if pending:
                client, cluster = _client(workers, scheduler, security, dashboard)
            if not resume:
                create_directory(spec, out_dir, command)
            if pending:
                _run_with_progress(client, spec, out_dir, pending, len(done),
                                   keep_signals, progress)
            interrupted = False
        finally:
            if client is not None:
                _close(client, cluster, quick=interrupted)
        return write_results(out_dir, spec)[0]


def _run_with_progress(client, spec, out_dir, pending, done, keep_signals, progress):
    """Run the pending pairs, appending each row to the row log, with a progress bar."""
    from tqdm import tqdm
    previous, _ = read_row_log(out_dir, spec)
    counts = {"failed": sum(not r.get("success") for r in previous),
              "errors": sum(r.get("cause") == "error" for r in previous)}
    rows_path = out_dir / ROWS_FILE
    with tqdm(total=len(pending) + done, initial=done, unit="trial",
              disable=not progress, desc=f"sweep {spec.experiment}") as bar, \
            open(rows_path, "a") as rows:
        def record(row):
            _append_row(rows, row, rows_path)
            counts["failed"] += not row.get("success")
            counts["errors"] += row.get("cause") == "error"
            bar.set_postfix(counts, refresh=False)
            bar.update(1)
        _run_pairs(client, spec, out_dir, pending, keep_signals, record)


def write_results(out_dir, spec):
    """trials.parquet, summary.json and report.md from the (whole) row log; return the
    trial table and the summary."""
    from tactile_drake.sweep.report import write_report
    table = _table(read_row_log(out_dir, spec)[0])
    _write_table(out_dir, table)
    _, meta = read_sweep_directory(out_dir)
    return table, write_report(out_dir, table, spec, meta.get("command", ""),
                               meta.get("variants"))


def sweep_from_spec(spec_ref, out_dir, overrides=(), *, workers=None, scheduler=None,
                    resume=False, keep_signals=False, progress=True, command="",
                    dashboard=False):
    """Check the bounds, load the spec (a file or a shipped name, `--set` overrides) and
    its plugins, check it against the experiment's scenario before any trial, and run
    it; return the trial table."""
    from tactile_drake.sweep import experiments_api as api
    from tactile_drake.sweep.spec import check_spec, load_plugins, load_spec
    check_workers(workers)
    if scheduler:
        if workers is not None or dashboard:
            raise SweepSpecError("--workers and --dashboard are the local cluster's; with "
                                 "--scheduler the cluster's own workers run the trials")
        check_scheduler_address(scheduler)
    if dashboard and importlib.util.find_spec("bokeh") is None:
        raise SweepSpecError("--dashboard needs the bokeh package (pip install bokeh)")
    spec = load_spec(spec_ref, overrides)
    load_plugins(spec)
    check_spec(spec, lambda: api.default_scenario(spec.experiment), api.load_scenario)
    return run_sweep(spec, out_dir, workers, scheduler, resume, keep_signals, progress,
                     command, dashboard)


def _check_log_is_whole(out_dir, spec):
    """Refuse a row log cut short, or lacking rows the table holds."""
    log, table_path = out_dir / ROWS_FILE, out_dir / TABLE_FILE
    rows, torn = read_row_log(out_dir, spec)
    if torn:
        raise SweepDirectoryError(
            f"'{log}' line {torn} is cut short (the sweep was stopped while writing it): "
            "`tactile-drake sweep SPEC --out DIR --resume` finishes the sweep")
    if not table_path.exists():
        return
    try:
        table = _read_parquet(table_path)
    except SweepDirectoryError:
        return  # the whole log rebuilds it
    if "trial" not in table or "variant" not in table:
        return  # no table of rows: likewise
    # Whatever the spec says (it may be what is damaged), no row of the table is lost.
    lost = set(zip(table["trial"].tolist(), table["variant"].tolist())) - {
        (r["trial"], r["variant"]) for r in rows}
    if lost:
        trial, variant = min(lost, key=repr)
        raise SweepDirectoryError(
            f"'{log}' lacks {len(lost)} of the rows '{table_path}' holds (e.g. trial "
            f"{trial} of '{variant}'): the row log is not whole; restore it, or remove it "
            "to analyse the table")


def reanalyze_sweep(out_dir):
    """Rebuild trials.parquet, summary.json and report.md: from trials.jsonl when the row
    log is there and whole (it holds every finished row, also those of a killed sweep),
    else from trials.parquet; a log cut short, or lacking rows the table holds, is
    refused. Return the summary."""
    from tactile_drake.sweep.report import write_report
    out_dir = Path(out_dir)
    with writer_lock(out_dir, WHAT):
        spec, meta = read_sweep_directory(out_dir)
        log = (out_dir / ROWS_FILE).exists()
        if log:
            _check_log_is_whole(out_dir, spec)
        if log or not (out_dir / TABLE_FILE).exists():  # neither: stopped before a row
            return write_results(out_dir, spec)[1]
        return write_report(out_dir, read_table(out_dir, spec), spec,
                            meta.get("command", ""), meta.get("variants"))
