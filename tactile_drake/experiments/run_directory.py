"""Run directories: written under a temporary name and renamed into place only when the
run has finished, so an interrupted run never leaves a directory that looks complete.

Nothing the tool did not write is ever deleted: a staging directory is removed only when
it holds the marker file written into it first, and --overwrite replaces only a
directory that is recognisably a run directory (its files and figures, nothing else).
Every target is checked (its path, and that its folder can be written) before anything
runs; an OSError while writing becomes a RunDirectoryError naming the path. A target that
is not a regular file or directory (a device such as /dev/null, a FIFO, a socket) is
refused, never replaced. Every file is written beside its target and renamed over it only
when whole (`write_atomically`). One process at a time writes a directory: it holds the
directory's lock (`writer_lock`, a file `.NAME.lock` beside it, removed when done), and a
second writer is refused naming the first one's pid.
"""

import contextlib
import errno
import fcntl
import json
import os
import secrets
import shutil
import stat
import tempfile
from pathlib import Path

import numpy as np

from tactile_drake.errors import RunDirectoryError

PARTIAL_SUFFIX = ".partial"
STAGING_MARKER = ".tactile-drake-staging"  # written first into every staging directory
RUN_FILES = ("scenario.yaml", "metrics.json", "signals.npz")
FIGURES = "figures"


def refuse_unsafe_path(path, what):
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


def _is_regular_file(path):
    try:
        return stat.S_ISREG(os.lstat(path).st_mode)
    except OSError:
        return False


def is_run_directory(path):
    """True for a directory holding only what a run writes (scenario.yaml, metrics.json,
    signals.npz as regular files, figures/ of PNGs), at least its metrics.json; a
    directory or a link named like one of its files makes it someone else's."""
    path = Path(path)
    if path.is_symlink() or not path.is_dir():
        return False
    entries = list(path.iterdir())
    names = {p.name for p in entries}
    if "metrics.json" not in names or not names <= {*RUN_FILES, FIGURES}:
        return False
    if not all(_is_regular_file(p) for p in entries if p.name != FIGURES):
        return False
    figures = path / FIGURES
    return not figures.exists() or (figures.is_dir() and not figures.is_symlink() and all(
        _is_regular_file(p) and p.suffix == ".png" for p in figures.iterdir()))


def _staging_of(out_dir):
    return out_dir.with_name(out_dir.name + PARTIAL_SUFFIX)


def check_target(out_dir, overwrite):
    """Refuse, before anything runs, a run directory that cannot or may not be written:
    an unsafe path, an existing one without `overwrite`, one that is not a run directory
    even with it, a staging directory the tool did not make, a folder it cannot write."""
    what = "run directory"
    refuse_unsafe_path(out_dir, what)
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


_KINDS = ((stat.S_ISDIR, "a directory"), (stat.S_ISLNK, "a symbolic link"),
          (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
          (stat.S_ISFIFO, "a FIFO"), (stat.S_ISSOCK, "a socket"))


def refuse_unless_regular_file(path, what):
    """Refuse a target that exists and is not a regular file (a directory, a link, a
    device such as /dev/null, a FIFO, a socket): writing would replace it."""
    try:
        mode = os.lstat(path).st_mode
    except OSError:
        return  # no such file (or its folder is wrong: the folder's check names that)
    for test, kind in _KINDS:
        if test(mode):
            raise RunDirectoryError(f"{what} '{path}' is {kind}, not a regular file; "
                                    "choose another path")


def check_file_target(path, what, make_folder=False):
    """Refuse a file to be written later (e.g. the Meshcat replay) whose folder is missing
    (unless `make_folder`) or cannot be written, or which exists and is not a regular
    file."""
    path = Path(path)
    if not str(path).strip() or path.name in ("", ".", ".."):
        raise RunDirectoryError(f"{what} '{path}' does not name a file")
    refuse_unless_regular_file(path, what)
    if not make_folder and not path.parent.exists():
        raise RunDirectoryError(f"{what} '{path}': folder '{path.parent}' does not exist")
    _probe_folder(path.parent, what, path)


def write_atomically(path, write, what):
    """Write `path` whole or not at all: `write(tmp)` fills a new file beside it, which
    is renamed over `path` only when `write` returns. A target that is not a regular
    file is refused; an OSError becomes a RunDirectoryError naming the path (the
    temporary file is removed)."""
    path = Path(path)
    refuse_unless_regular_file(path, what)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}"
                         f"{PARTIAL_SUFFIX}")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
        write(tmp)
        os.replace(tmp, path)
    except BaseException as e:
        tmp.unlink(missing_ok=True)
        if isinstance(e, OSError):
            raise RunDirectoryError(f"cannot write {what} '{path}': "
                                    f"{e.strerror or e}") from None
        raise
    return path


def write_file(path, text, what):
    """Write `text` to `path` whole or not at all (`write_atomically`)."""
    return write_atomically(path, lambda tmp: tmp.write_text(text), what)


def save_figure(fig, path, dpi=110):
    """Save a matplotlib figure whole or not at all (a full disk or `ulimit -f` leaves the
    previous file, not a truncated one)."""
    path = Path(path)
    return write_atomically(
        path, lambda tmp: fig.savefig(tmp, dpi=dpi, format=path.suffix.lstrip(".")),
        "figure")


LOCK_TEXT = "tactile-drake writer pid "


def lock_file_of(directory):
    """The lock file of a run or sweep directory: `.NAME.lock` beside it (the directory
    itself may not exist yet, and a run directory is replaced whole)."""
    directory = Path(directory)
    return directory.parent.resolve() / f".{directory.name}.lock"


def _take_lock(path, directory, what):
    """An open descriptor of `path`, flock'ed by this process and holding its pid."""
    for _ in range(100):  # again only when a holder removed the file as we opened it
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o644)
        except OSError as e:
            kind = "a symbolic link" if e.errno == errno.ELOOP else e.strerror
            raise RunDirectoryError(f"cannot lock {what} '{directory}': '{path}' is "
                                    f"{kind}") from None
        try:
            opened = os.fstat(fd)
            if not stat.S_ISREG(opened.st_mode):
                raise RunDirectoryError(f"cannot lock {what} '{directory}': '{path}' is "
                                        "not a regular file")
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = os.pread(fd, 100, 0).decode(errors="replace")
                pid = holder.removeprefix(LOCK_TEXT).strip() or "(starting)"
                raise RunDirectoryError(
                    f"{what} '{directory}' is being written by process {pid} (its lock "
                    f"'{path}'); wait for it to finish or choose another path") from None
            try:
                current = os.stat(path, follow_symlinks=False)
            except FileNotFoundError:
                current = None
            if current is None or (current.st_ino, current.st_dev) != (
                    opened.st_ino, opened.st_dev):
                os.close(fd)
                continue
            content = os.pread(fd, 100, 0).decode(errors="replace")
            if content and not content.startswith(LOCK_TEXT):
                raise RunDirectoryError(f"cannot lock {what} '{directory}': '{path}' "
                                        "exists and was not written by tactile-drake; "
                                        "move it away")
            os.ftruncate(fd, 0)
            os.pwrite(fd, f"{LOCK_TEXT}{os.getpid()}\n".encode(), 0)
            return fd
        except BaseException:
            with contextlib.suppress(OSError):
                os.close(fd)
            raise
    raise RunDirectoryError(f"cannot lock {what} '{directory}': '{path}' keeps changing")


@contextlib.contextmanager
def writer_lock(directory, what="run directory"):
    """Be the one process writing `directory` while the block runs: a second one (any
    process) is refused with a RunDirectoryError naming this one's pid. The lock is an
    flock, so a killed writer's lock is free at once (its file is taken over)."""
    directory = Path(directory)
    path = lock_file_of(directory)
    _probe_folder(path.parent, what, directory)
    fd = _take_lock(path, directory, what)
    try:
        yield path
    finally:
        with contextlib.suppress(OSError):
            os.unlink(path)
        os.close(fd)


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
    # A file object, so numpy does not append '.npz' to the temporary name.
    def write(tmp):
        with open(tmp, "wb") as handle:
            np.savez_compressed(handle, **{k: np.asarray(v) for k, v in signals.items()})
    write_atomically(path, write, "signals")


def write_metrics(path, metrics):
    write_file(path, json.dumps(metrics, indent=2, sort_keys=True) + "\n", "metrics")
