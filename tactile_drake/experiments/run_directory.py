"""Run directories: written under a temporary name and renamed into place only when the
run has finished, so an interrupted run never leaves a directory that looks complete.

Nothing the tool did not write is ever deleted: a staging directory is removed only when
it holds the marker file written into it first, and --overwrite replaces only a
directory that is recognisably a run directory (its files and figures, nothing else).
Every target is checked (its path, and that its folder can be written) before anything
runs; an OSError while writing becomes a RunDirectoryError naming the path.
"""

import contextlib
import json
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from tactile_drake.errors import RunDirectoryError

PARTIAL_SUFFIX = ".partial"
STAGING_MARKER = ".tactile-drake-staging"  # written first into every staging directory
RUN_FILES = ("scenario.yaml", "metrics.json", "signals.npz")
FIGURES = "figures"


def _refuse_unsafe_path(path, what):
    """Refuse a target that names no directory of its own ('', '.', '..', '/'), a
    symlink, or the home or current directory (or one above it)."""
    text = str(path)
    if not text.strip() or Path(text).name in ("", ".", ".."):
        raise RunDirectoryError(f"{what} '{text}' does not name a new directory; give a "
                                "path ending in a directory name, e.g. runs/NAME")
    path = Path(text)
    if path.is_symlink():
        raise RunDirectoryError(f"{what} '{path}' is a symbolic link (to "
                                f"'{os.readlink(path)}'); give the real path instead")
    absolute = path.parent.resolve() / path.name
    cwd = Path.cwd().resolve()
    if absolute in (Path.home().resolve(), cwd) or absolute in cwd.parents:
        raise RunDirectoryError(f"{what} '{path}' is {absolute}, the home or current "
                                "directory or one above it; choose a directory of its own")


def _probe_folder(folder, what, path):
    """Create `folder` (and its parents) and write a scratch file in it, so a folder
    under a file, on a read-only filesystem or in /proc fails now, not after the run."""
    ancestor = Path(folder)
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise RunDirectoryError(f"{what} '{path}': '{ancestor}' is not a directory")
    try:
        Path(folder).mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as e:
        raise RunDirectoryError(f"{what} '{path}': cannot write in '{folder}': "
                                f"{e.strerror or e}") from None


def is_run_directory(path):
    """True for a directory holding only what a run writes (scenario.yaml, metrics.json,
    signals.npz, figures/ of PNGs), at least its metrics.json."""
    path = Path(path)
    if path.is_symlink() or not path.is_dir():
        return False
    names = {p.name for p in path.iterdir()}
    if "metrics.json" not in names or not names <= {*RUN_FILES, FIGURES}:
        return False
    figures = path / FIGURES
    return not figures.exists() or (figures.is_dir() and not figures.is_symlink() and all(
        p.is_file() and p.suffix == ".png" for p in figures.iterdir()))


def _staging_of(out_dir):
    return out_dir.with_name(out_dir.name + PARTIAL_SUFFIX)


def check_target(out_dir, overwrite):
    """Refuse, before anything runs, a run directory that cannot or may not be written:
    an unsafe path, an existing one without `overwrite`, one that is not a run directory
    even with it, a staging directory the tool did not make, a folder it cannot write."""
    what = "run directory"
    _refuse_unsafe_path(out_dir, what)
    out_dir = Path(out_dir)
    if out_dir.exists():
        if not overwrite:
            raise RunDirectoryError(f"run directory '{out_dir}' exists; pass --overwrite "
                                    "to replace it or choose another --out")
        if not out_dir.is_dir():
            raise RunDirectoryError(f"'{out_dir}' exists and is not a directory")
        if any(out_dir.iterdir()) and not is_run_directory(out_dir):
            raise RunDirectoryError(
                f"'{out_dir}' is not a run directory (it holds other files than "
                "scenario.yaml, metrics.json, signals.npz and figures/); --overwrite "
                "replaces only a run directory: choose another --out")
    staging = _staging_of(out_dir)
    if (staging.exists() or staging.is_symlink()) and not (
            staging.is_dir() and not staging.is_symlink()
            and (staging / STAGING_MARKER).is_file()):
        raise RunDirectoryError(f"'{staging}' exists and was not made by tactile-drake; "
                                "move it away or choose another --out")
    _probe_folder(out_dir.parent, what, out_dir)


def check_file_target(path, what, make_folder=False):
    """Refuse a file to be written later (e.g. the Meshcat replay) whose folder is missing
    (unless `make_folder`) or cannot be written, or which is a directory."""
    path = Path(path)
    if not str(path).strip() or path.name in ("", ".", ".."):
        raise RunDirectoryError(f"{what} '{path}' does not name a file")
    if path.is_dir():
        raise RunDirectoryError(f"{what} '{path}' is a directory")
    if not make_folder and not path.parent.exists():
        raise RunDirectoryError(f"{what} '{path}': folder '{path.parent}' does not exist")
    _probe_folder(path.parent, what, path)


def write_file(path, text, what):
    """Write `text` to `path` whole or not at all: through a temporary file beside it,
    renamed into place; an OSError becomes a RunDirectoryError naming the path."""
    path = Path(path)
    tmp = path.with_name(path.name + PARTIAL_SUFFIX)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp.write_text(text)
        os.replace(tmp, path)
    except OSError as e:
        tmp.unlink(missing_ok=True)
        raise RunDirectoryError(f"cannot write {what} '{path}': {e.strerror or e}") \
            from None
    return path


@contextlib.contextmanager
def staged_run_directory(out_dir, overwrite=False):
    """Yield a fresh staging directory; on success it replaces `out_dir`, on any error
    (KeyboardInterrupt included) it is removed. An OSError while writing becomes a
    RunDirectoryError naming the path."""
    out_dir = Path(out_dir)
    check_target(out_dir, overwrite)
    staging = _staging_of(out_dir)
    shutil.rmtree(staging, ignore_errors=True)  # ours: check_target found the marker
    try:
        staging.mkdir()
        (staging / STAGING_MARKER).write_text("written by tactile-drake while a run is "
                                              "being staged; removed when it is done\n")
        (staging / FIGURES).mkdir()
        yield staging
        (staging / STAGING_MARKER).unlink()
        if out_dir.exists():
            if any(out_dir.iterdir()) and not is_run_directory(out_dir):
                raise RunDirectoryError(f"'{out_dir}' changed during the run and is no "
                                        "longer a run directory; not replaced")
            shutil.rmtree(out_dir)
        staging.rename(out_dir)
    except OSError as e:
        shutil.rmtree(staging, ignore_errors=True)
        where = f" ('{e.filename}')" if e.filename else ""
        raise RunDirectoryError(f"cannot write run directory '{out_dir}'{where}: "
                                f"{e.strerror or e}") from None
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise


def write_signals(path, signals):
    """signals: name -> array; each logged signal `X` has its sample times in `X.t`."""
    np.savez_compressed(path, **{k: np.asarray(v) for k, v in signals.items()})


def write_metrics(path, metrics):
    Path(path).write_text(json.dumps(metrics, indent=2, sort_keys=True) + "\n")
