"""Trials in a child process: a C++ abort or a hang ends that process, not the sweep.

One long-lived child per sweep worker serves trial after trial (so the cost of starting
Python and importing pydrake is paid once); it is restarted after a crash or a timeout.
Protocol: one JSON request line on the child's stdin; back on a pipe of its own (the
child's stdout is handed to stderr, so C++ prints cannot corrupt it) one line
{"started": params} once the trial's scenario is loaded, then the row's line. The trial's
timeout runs from "started": the child's start-up (imports, plugins, scenario) is not the
trial's, and has a bound of its own (STARTUP_TIMEOUT_S). The child ignores Ctrl-C (the
sweep's main process handles it) and exits when its parent does.
"""

import json
import os
import select
import signal
import subprocess
import sys
import tempfile
import threading
import time

from tactile_drake.sweep.spec import dump_spec, load_spec_text
from tactile_drake.sweep.trial import error_row, run_trial

_STDERR_TAIL_CHARS = 600
STARTUP_TIMEOUT_S = 300.0  # from the request to "started": start-up, plugins, scenario
_PARENT_POLL_S = 0.5


class TrialProcess:
    """A child `python -m tactile_drake.sweep.isolation` that runs trials on request."""

    def __init__(self):
        self._proc = None
        self._stderr = None
        self._buffer = b""

    def _start(self):
        self._stderr = tempfile.TemporaryFile()
        self._buffer = b""
        self._proc = subprocess.Popen(
            [sys.executable, "-m", "tactile_drake.sweep.isolation"],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self._stderr, bufsize=0)

    def _stderr_tail(self):
        self._stderr.seek(0, os.SEEK_END)
        size = self._stderr.tell()
        self._stderr.seek(max(0, size - _STDERR_TAIL_CHARS))
        return self._stderr.read().decode(errors="replace").strip()

    def stop(self):
        if self._proc is not None:
            self._proc.kill()
            self._proc.wait()
            self._stderr.close()
        self._proc = None

    def _read_line(self, timeout_s):
        """The child's next line; None when none came within `timeout_s`, '' when the
        child closed its end (it died)."""
        deadline = time.monotonic() + timeout_s
        fd = self._proc.stdout.fileno()
        while b"\n" not in self._buffer:
            remaining = deadline - time.monotonic()
            if remaining <= 0 or not select.select([fd], [], [], remaining)[0]:
                return None
            chunk = os.read(fd, 1 << 16)
            if not chunk:
                return ""
            self._buffer += chunk
        line, _, self._buffer = self._buffer.partition(b"\n")
        return line.decode(errors="replace")

    def _died(self, spec, index, variant, elapsed, params):
        code = self._proc.wait()
        tail = self._stderr_tail()
        self.stop()
        how = f"signal {-code}" if code < 0 else f"exit status {code}"
        return error_row(spec, index, variant,
                         f"trial process died ({how})" + (f": {tail}" if tail else ""),
                         elapsed, params)

    def run(self, spec, index, variant, signals_dir=None):
        """The trial's row; a crash or a timeout becomes an error row, and the next
        trial gets a fresh child."""
        if self._proc is None or self._proc.poll() is not None:
            self.stop()
            self._start()
        request = {"spec": dump_spec(spec), "index": index, "variant": variant,
                   "signals_dir": str(signals_dir) if signals_dir else None}
        try:
            self._proc.stdin.write((json.dumps(request) + "\n").encode())
        except BrokenPipeError:
            pass  # the child died starting up; its exit status tells why below
        line = self._read_line(STARTUP_TIMEOUT_S)
        if line is None:
            self.stop()
            return error_row(spec, index, variant, "timeout: the trial process did not "
                             f"start the trial within {STARTUP_TIMEOUT_S:g} s", 0.0)
        if line == "":
            return self._died(spec, index, variant, 0.0, None)
        message = json.loads(line)
        if "started" not in message:
            return message  # the trial ended before it started (its scenario refused)
        params, start = message["started"], time.perf_counter()
        line = self._read_line(spec.trial_timeout_s)
        elapsed = time.perf_counter() - start
        if line is None:
            self.stop()
            return error_row(spec, index, variant,
                             f"timeout: still running after {spec.trial_timeout_s:g} s",
                             elapsed, params)
        if line == "":
            return self._died(spec, index, variant, elapsed, params)
        return json.loads(line)


def _exit_with_parent():
    """Exit when the parent (the sweep's worker) is gone, also mid-trial."""
    parent = os.getppid()

    def watch():
        while os.getppid() == parent:
            time.sleep(_PARENT_POLL_S)
        os._exit(1)
    threading.Thread(target=watch, daemon=True).start()


def serve():
    """The child's loop: read requests, write rows, until stdin closes."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _exit_with_parent()
    protocol = os.fdopen(os.dup(1), "w", buffering=1)
    os.dup2(2, 1)  # stray prints (ours or C++'s) go to stderr, not into the protocol
    sys.stdout = sys.stderr
    from tactile_drake.sweep import experiments_api  # noqa: F401 (imported before any trial)
    for line in sys.stdin:
        request = json.loads(line)
        spec = load_spec_text(request["spec"])
        row = run_trial(spec, request["index"], request["variant"], request["signals_dir"],
                        on_start=lambda params: protocol.write(
                            json.dumps({"started": params}) + "\n"))
        protocol.write(json.dumps(row) + "\n")


if __name__ == "__main__":
    serve()
