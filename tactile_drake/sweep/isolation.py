"""Trials in a child process: a C++ abort or a hang ends that process, not the sweep.

One long-lived child per sweep worker serves trial after trial (so the cost of starting
Python and importing pydrake is paid once); it is restarted after a crash or a timeout.
Protocol: one JSON request line on the child's stdin, one JSON row line back on a pipe
of its own (the child's stdout is handed to stderr, so C++ prints cannot corrupt it).
"""

import json
import os
import select
import subprocess
import sys
import tempfile
import time

from tactile_drake.sweep.spec import dump_spec, load_spec_text
from tactile_drake.sweep.trial import error_row, run_trial

_STDERR_TAIL_CHARS = 600


class TrialProcess:
    """A child `python -m tactile_drake.sweep.isolation` that runs trials on request."""

    def __init__(self):
        self._proc = None
        self._stderr = None

    def _start(self):
        self._stderr = tempfile.TemporaryFile()
        self._proc = subprocess.Popen(
            [sys.executable, "-m", "tactile_drake.sweep.isolation"],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self._stderr,
            text=True, bufsize=1)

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

    def run(self, spec, index, variant, signals_dir=None):
        """The trial's row; a crash or a timeout becomes an error row, and the next
        trial gets a fresh child."""
        if self._proc is None or self._proc.poll() is not None:
            self.stop()
            self._start()
        request = {"spec": dump_spec(spec), "index": index, "variant": variant,
                   "signals_dir": str(signals_dir) if signals_dir else None}
        start = time.perf_counter()
        try:
            self._proc.stdin.write(json.dumps(request) + "\n")
            self._proc.stdin.flush()
        except BrokenPipeError:
            pass  # the child died starting up; its exit status tells why below
        ready, _, _ = select.select([self._proc.stdout], [], [], spec.trial_timeout_s)
        line = self._proc.stdout.readline() if ready else ""
        if line:
            return json.loads(line)
        elapsed = time.perf_counter() - start
        if not ready:
            self.stop()
            return error_row(spec, index, variant,
                             f"timeout: still running after {spec.trial_timeout_s:g} s",
                             elapsed)
        code = self._proc.wait()
        tail = self._stderr_tail()
        self.stop()
        how = f"signal {-code}" if code < 0 else f"exit status {code}"
        return error_row(spec, index, variant,
                         f"trial process died ({how})" + (f": {tail}" if tail else ""),
                         elapsed)


def serve():
    """The child's loop: read requests, write rows, until stdin closes."""
    protocol = os.fdopen(os.dup(1), "w", buffering=1)
    os.dup2(2, 1)  # stray prints (ours or C++'s) go to stderr, not into the protocol
    sys.stdout = sys.stderr
    for line in sys.stdin:
        request = json.loads(line)
        spec = load_spec_text(request["spec"])
        row = run_trial(spec, request["index"], request["variant"],
                        request["signals_dir"])
        protocol.write(json.dumps(row) + "\n")


if __name__ == "__main__":
    serve()
