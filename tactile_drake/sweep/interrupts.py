"""Ctrl-C in a sweep is the main process's alone: the terminal sends it to the whole
process group, so the local cluster's workers (this plugin) and the trial processes
(isolation.serve) ignore it, and the main process closes them."""

import signal
import threading

from distributed import WorkerPlugin


class IgnoreInterrupts(WorkerPlugin):
    """A Dask worker plugin: the worker process ignores SIGINT (also when restarted)."""
    name = "tactile-drake-ignore-interrupts"

    def setup(self, worker):
        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, signal.SIG_IGN)
