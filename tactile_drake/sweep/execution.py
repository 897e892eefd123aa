"""Run a sweep on Dask distributed: a LocalCluster of single-threaded worker processes
(one per core) by default, or an existing cluster by its scheduler's address.

Every finished row is appended to `trials.jsonl` (flushed and synced) before the next is
reported, so a killed sweep loses at most the trials in flight; `resume` runs only the
missing (trial, variant) pairs and refuses a spec that changed. At the end the rows go to
`trials.parquet`, and `summary.json` and `report.md` are written from them.
"""

import json
import logging
import os
import socket
from pathlib import Path

import pandas as pd

from tactile_drake.sweep.spec import SweepSpecError, dump_spec, spec_fingerprint

ROWS_FILE = "trials.jsonl"
TABLE_FILE = "trials.parquet"
SPEC_FILE = "spec.yaml"
META_FILE = "sweep.json"

_trial_process = None  # one per worker process, reused across its trials


def run_trial_task(spec, index, variant, signals_dir):
    """The Dask task: the trial in this worker's trial process, with the worker's name."""
    global _trial_process
    from tactile_drake.sweep.isolation import TrialProcess
    if _trial_process is None:
        _trial_process = TrialProcess()
    row = _trial_process.run(spec, index, variant, signals_dir)
    try:
        from distributed import get_worker
        row["worker"] = get_worker().address
    except ValueError:  # not on a Dask worker (called directly)
        row["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    return row


def read_rows(out_dir):
    """The rows written so far (a torn last line from a kill is ignored)."""
    path = Path(out_dir) / ROWS_FILE
    rows = []
    if path.is_file():
        for line in path.read_text().splitlines():
            try:
                rows.append(json.loads(line))
            except json.JSONDecodeError:
                continue
    return rows


def _append_row(handle, row):
    handle.write(json.dumps(row) + "\n")
    handle.flush()
    os.fsync(handle.fileno())


def prepare_directory(spec, out_dir, resume, command=""):
    """Create the sweep directory (or check it for --resume); return the done pairs."""
    out_dir = Path(out_dir)
    fingerprint = spec_fingerprint(spec)
    meta_path = out_dir / META_FILE
    if resume:
        if not meta_path.is_file():
            raise SweepSpecError(f"--resume: '{out_dir}' is not a sweep directory "
                                 f"({META_FILE} is missing)")
        old = json.loads(meta_path.read_text())
        if old.get("fingerprint") != fingerprint:
            raise SweepSpecError(f"--resume: the spec differs from the one '{out_dir}' was "
                                 f"started with (see {out_dir / SPEC_FILE}); run it into "
                                 "another --out")
        rows = read_rows(out_dir)
        # Drop a torn last line (a kill mid-write) so the next row starts a line of its own.
        staged = out_dir / (ROWS_FILE + ".tmp")
        staged.write_text("".join(json.dumps(r) + "\n" for r in rows))
        staged.replace(out_dir / ROWS_FILE)
        return {(r["trial"], r["variant"]) for r in rows}
    if out_dir.exists() and any(out_dir.iterdir()):
        raise SweepSpecError(f"sweep directory '{out_dir}' exists and is not empty; pass "
                             "--resume to finish it or choose another --out")
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / SPEC_FILE).write_text(dump_spec(spec))
    # The variants' order is the spec file's (the first is the paired comparisons'
    # reference); spec.yaml, dumped by Drake, lists mappings sorted.
    meta_path.write_text(json.dumps({"fingerprint": fingerprint, "command": command,
                                     "experiment": spec.experiment,
                                     "variants": spec.variant_names()}, indent=2) + "\n")
    return set()


def _client(workers, scheduler):
    from distributed import Client, LocalCluster
    if scheduler:
        return Client(scheduler), None
    cluster = LocalCluster(n_workers=workers or os.cpu_count(), threads_per_worker=1,
                           processes=True, dashboard_address=":0",
                           silence_logs=logging.ERROR)
    return Client(cluster), cluster


def write_table(out_dir):
    """trials.parquet from the rows, sorted by trial and variant."""
    rows = read_rows(out_dir)
    table = pd.DataFrame(rows)
    if not table.empty:
        table = table.sort_values(["trial", "variant"], kind="stable").reset_index(drop=True)
    table.to_parquet(Path(out_dir) / TABLE_FILE, index=False)
    return table


def run_sweep(spec, out_dir, workers=None, scheduler=None, resume=False,
              keep_signals=False, progress=True, command=""):
    """Run every (trial, variant) pair not yet done; return the trial table."""
    from distributed import as_completed
    from tqdm import tqdm

    from tactile_drake.sweep.report import write_report

    out_dir = Path(out_dir)
    done = prepare_directory(spec, out_dir, resume, command)
    pending = [(i, v) for i in range(spec.trials) for v in spec.variants
               if (i, v) not in done]
    previous = read_rows(out_dir)
    failed = sum(1 for r in previous if not r.get("success"))
    errors = sum(1 for r in previous if r.get("cause") == "error")
    client, cluster = _client(workers, scheduler)
    try:
        futures = [client.submit(run_trial_task, spec, i, v,
                                 str(out_dir / "signals" / f"trial-{i:05d}-{v}")
                                 if keep_signals else None, pure=False)
                   for i, v in pending]
        bar = tqdm(total=len(pending) + len(done), initial=len(done), unit="trial",
                   disable=not progress, desc=f"sweep {spec.experiment}")
        with open(out_dir / ROWS_FILE, "a") as rows:
            for _, row in as_completed(futures, with_results=True):
                _append_row(rows, row)
                failed += not row.get("success")
                errors += row.get("cause") == "error"
                bar.set_postfix(failed=failed, errors=errors, refresh=False)
                bar.update(1)
        bar.close()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    table = write_table(out_dir)
    meta = json.loads((out_dir / META_FILE).read_text())
    write_report(out_dir, table, spec, meta.get("command", command))
    return table


def is_sweep_directory(path):
    return (Path(path) / META_FILE).is_file()


def sweep_from_spec(spec_ref, out_dir, overrides=(), *, workers=None, scheduler=None,
                    resume=False, keep_signals=False, progress=True, command=""):
    """Load the spec (a file or a shipped name, `--set` overrides), check it against
    the experiment's scenario before any trial, and run it; return the trial table."""
    from tactile_drake.sweep import experiments_api as api
    from tactile_drake.sweep.spec import check_spec, load_plugins, load_spec
    spec = load_spec(spec_ref, overrides)
    load_plugins(spec)
    check_spec(spec, lambda: api.default_scenario(spec.experiment), api.load_scenario)
    return run_sweep(spec, out_dir, workers, scheduler, resume, keep_signals, progress,
                     command)


def reanalyze_sweep(out_dir):
    """Rebuild summary.json and report.md from trials.parquet — first rebuilt from
    trials.jsonl when the row log is there (it holds every finished row, also those of a
    killed sweep)."""
    from tactile_drake.sweep.report import write_report
    from tactile_drake.sweep.spec import load_spec_text
    out_dir = Path(out_dir)
    spec = load_spec_text((out_dir / SPEC_FILE).read_text())
    if (out_dir / ROWS_FILE).is_file() or not (out_dir / TABLE_FILE).is_file():
        table = write_table(out_dir)
    else:
        table = pd.read_parquet(out_dir / TABLE_FILE)
    meta = json.loads((out_dir / META_FILE).read_text())
    return write_report(out_dir, table, spec, meta.get("command", ""),
                        meta.get("variants"))
