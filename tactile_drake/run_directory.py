"""Run directories: written under a temporary name and renamed into place only when the
run has finished, so an interrupted run never leaves a directory that looks complete."""

import contextlib
import json
import shutil
from pathlib import Path

import numpy as np

from tactile_drake.errors import RunDirectoryError

PARTIAL_SUFFIX = ".partial"


def check_target(out_dir, overwrite):
    """Refuse an existing run directory unless `overwrite` (before anything runs)."""
    out_dir = Path(out_dir)
    if out_dir.exists() and not overwrite:
        raise RunDirectoryError(f"run directory '{out_dir}' exists; pass --overwrite to "
                                "replace it or choose another --out")
    if out_dir.exists() and not out_dir.is_dir():
        raise RunDirectoryError(f"'{out_dir}' exists and is not a directory")


def check_file_target(path, what):
    """Refuse a file to be written later (e.g. the Meshcat replay) whose folder is missing
    or which is a directory (before anything runs)."""
    path = Path(path)
    if not path.parent.is_dir():
        raise RunDirectoryError(f"{what} '{path}': folder '{path.parent}' does not exist")
    if path.is_dir():
        raise RunDirectoryError(f"{what} '{path}' is a directory")


@contextlib.contextmanager
def staged_run_directory(out_dir, overwrite=False):
    """Yield a fresh staging directory; on success it replaces `out_dir`, on any error
    (KeyboardInterrupt included) it is removed."""
    out_dir = Path(out_dir)
    check_target(out_dir, overwrite)
    staging = out_dir.with_name(out_dir.name + PARTIAL_SUFFIX)
    shutil.rmtree(staging, ignore_errors=True)
    (staging / "figures").mkdir(parents=True)
    try:
        yield staging
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    if out_dir.exists():
        shutil.rmtree(out_dir)
    staging.rename(out_dir)


def write_signals(path, signals):
    """signals: name -> array; each logged signal `X` has its sample times in `X.t`."""
    np.savez_compressed(path, **{k: np.asarray(v) for k, v in signals.items()})


def write_metrics(path, metrics):
    Path(path).write_text(json.dumps(metrics, indent=2, sort_keys=True) + "\n")
