"""Simulate a built experiment with progress, measure its wall time, log its signals with
the time each value was computed, and write its run directory (scenario.yaml,
signals.npz, metrics.json, figures/).

Time stamps: the Simulator publishes a periodic logger at t before the updates at t, so
a logger of a periodic system's output at t holds what that system computed at its
update one period earlier, t - period. Drake has no logger offset, and logging on the
system's own event would take a Python publish per sample, so each logged signal says
how its samples are stamped and `collect_signals` re-stamps them: `log_computed` for a
system's latched output (the sensors, the controllers), stamped at the update that
computed it; `log_as_read` for what is current at the instant (the plant's state, the
truth probe's reading of it), stamped when published. A sample stamped t is then what
the system computed from its inputs at t, and sensor, controller and truth line up.
"""

import dataclasses as dc
import sys
import time

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorStatus
from pydrake.systems.primitives import LogVectorOutput, VectorLogSink

from tactile_drake.errors import SimulationDivergedError
from tactile_drake.experiments.scenario import dump_scenario
from tactile_drake.experiments.run_directory import staged_run_directory, write_metrics, write_signals


ENDED_BY_DONE = "done"  # the monitor found the work done (a transfer: or the arm halted)
ENDED_BY_CAP = "duration_s"  # the run reached its duration_s
_TERMINATED = SimulatorStatus.ReturnReason.kReachedTerminationCondition


@dc.dataclass(frozen=True)
class RunTiming:
    """How a simulation ran: simulated seconds to its end, wall seconds, and what ended
    it (ENDED_BY_DONE or ENDED_BY_CAP)."""
    sim_time_s: float
    wall_time_s: float
    ended_by: str


def simulate_diagram(diagram, scenario, context_setup=None, progress=True, chunk_s=1.0,
                     events=(), monitor=None):
    """Run to scenario.duration_s in chunks, printing progress to stderr, or until
    `monitor(root context)` (a Simulator monitor, called after every step) returns
    EventStatus.ReachedTermination. `events` are (time_s, action(context)) pairs applied
    between steps at those times (e.g. a mass change). Returns (simulator, RunTiming)."""
    simulator = Simulator(diagram)
    ApplySimulatorConfig(scenario.simulator_config, simulator)
    if monitor is not None:
        simulator.set_monitor(monitor)
    if context_setup is not None:
        context_setup(simulator.get_mutable_context())
    simulator.Initialize()
    start = time.perf_counter()

    def advance_to(time_s):
        """Whether the monitor ended the run on the way."""
        try:
            return simulator.AdvanceTo(time_s).reason() == _TERMINATED
        except RuntimeError as e:
            if "non-finite" not in str(e):
                raise
            raise SimulationDivergedError(
                f"the simulation diverged at t = {simulator.get_context().get_time():.3f} "
                f"s (the plant's state became non-finite: at a coarse plant step the "
                f"contact solver can throw a stiff, dense object); a smaller "
                f"'plant_config.time_step' (this run's {scenario.plant_config.time_step} "
                f"s; e.g. 0.01) may run it") from None

    t, end, done = simulator.get_context().get_time(), scenario.duration_s, False
    pending = sorted(events, key=lambda e: e[0])
    while t < end - 1e-12 and not done:
        t = min(t + chunk_s, end)
        while pending and pending[0][0] <= t and not done:
            event_time, action = pending.pop(0)
            done = advance_to(event_time)
            if not done:
                action(simulator.get_mutable_context())
        done = done or advance_to(t)
        if progress:
            # One refreshed line on a terminal; a line every 10 chunks in a log.
            now = simulator.get_context().get_time()
            line = f"  sim {now:7.2f} / {end:.2f} s   wall {time.perf_counter() - start:6.1f} s"
            if sys.stderr.isatty():
                print("\r" + line, end="", file=sys.stderr, flush=True)
            elif round(t / chunk_s) % 10 == 0 or t >= end - 1e-12 or done:
                print(line + ("   done" if done else ""), file=sys.stderr, flush=True)
    if progress and sys.stderr.isatty():
        print(file=sys.stderr)
    return simulator, RunTiming(simulator.get_context().get_time(),
                                time.perf_counter() - start,
                                ENDED_BY_DONE if done else ENDED_BY_CAP)


@dc.dataclass(frozen=True)
class Log:
    """A logged signal: its sink, published every period_s from t = 0, and whether each
    sample is stamped one period earlier, at the update that computed it."""
    sink: VectorLogSink
    period_s: float
    computed_before: bool


def log_computed(builder, port, period):
    """Log `port`, the latched output of a system updated every `period` s from t = 0, at
    that period; each sample is stamped with the update that computed it (the initial
    value, which no update computed, is left out)."""
    return Log(LogVectorOutput(port, builder, period), period, True)


def log_as_read(builder, port, period):
    """Log `port` every `period` s, each sample stamped when published: for an output that
    is current at that instant (the plant's state, a reading of it), or for the value any
    system reads then (what the plant steps on)."""
    return Log(LogVectorOutput(port, builder, period), period, False)


def collect_signals(logs, context):
    """name -> logged data (samples × size) and name + '.t' -> each sample's time stamp
    (s): when its value was computed (module docstring)."""
    signals = {}
    for name, log in logs.items():
        data = log.sink.FindLog(context)
        t, values = data.sample_times(), data.data().T
        if log.computed_before:
            ticks = np.round(t / log.period_s) - 1  # on the update grid, as Drake's times
            keep = ticks >= 0
            t, values = ticks[keep] * log.period_s, values[keep]
        signals[name] = values
        signals[name + ".t"] = t
    return signals


def timing_metrics(timing):
    """metrics.json's timing keys from a RunTiming."""
    return {"sim_time_s": round(timing.sim_time_s, 9),
            "wall_time_s": round(timing.wall_time_s, 3),
            "real_time_factor": round(timing.sim_time_s / timing.wall_time_s, 3),
            "ended_by": timing.ended_by}


def write_run(out_dir, scenario, signals, metrics, make_figures, overwrite=False):
    """Stage and publish the run directory; `make_figures(figures_dir)` draws the PNGs."""
    with staged_run_directory(out_dir, overwrite) as staging:
        (staging / "scenario.yaml").write_text(dump_scenario(scenario))
        write_signals(staging / "signals.npz", signals)
        write_metrics(staging / "metrics.json", metrics)
        make_figures(staging / "figures")
