"""Simulate a built experiment with progress, measure its wall time, and write its run
directory (scenario.yaml, signals.npz, metrics.json, figures/)."""

import sys
import time

from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from tactile_drake.experiments.scenario import dump_scenario
from tactile_drake.experiments.run_directory import staged_run_directory, write_metrics, write_signals


def simulate_diagram(diagram, scenario, context_setup=None, progress=True, chunk_s=1.0,
                     events=()):
    """Run to scenario.duration_s in chunks, printing progress to stderr. `events` are
    (time_s, action(context)) pairs applied between steps at those times (e.g. a mass
    change). Returns (simulator, wall_time_s)."""
    simulator = Simulator(diagram)
    ApplySimulatorConfig(scenario.simulator_config, simulator)
    if context_setup is not None:
        context_setup(simulator.get_mutable_context())
    simulator.Initialize()
    start = time.perf_counter()
    t, end = simulator.get_context().get_time(), scenario.duration_s
    pending = sorted(events, key=lambda e: e[0])
    while t < end - 1e-12:
        t = min(t + chunk_s, end)
        while pending and pending[0][0] <= t:
            event_time, action = pending.pop(0)
            simulator.AdvanceTo(event_time)
            action(simulator.get_mutable_context())
        simulator.AdvanceTo(t)
        if progress:
            # One refreshed line on a terminal; a line every 10 chunks in a log.
            line = f"  sim {t:7.2f} / {end:.2f} s   wall {time.perf_counter() - start:6.1f} s"
            if sys.stderr.isatty():
                print("\r" + line, end="", file=sys.stderr, flush=True)
            elif round(t / chunk_s) % 10 == 0 or t >= end - 1e-12:
                print(line, file=sys.stderr, flush=True)
    if progress and sys.stderr.isatty():
        print(file=sys.stderr)
    return simulator, time.perf_counter() - start


def collect_signals(loggers, context):
    """name -> logged data (samples × size) and name + '.t' -> its sample times (s)."""
    signals = {}
    for name, logger in loggers.items():
        log = logger.FindLog(context)
        signals[name] = log.data().T
        signals[name + ".t"] = log.sample_times()
    return signals


def timing_metrics(sim_time_s, wall_time_s):
    return {"sim_time_s": sim_time_s, "wall_time_s": round(wall_time_s, 3),
            "real_time_factor": round(sim_time_s / wall_time_s, 3)}


def write_run(out_dir, scenario, signals, metrics, make_figures, overwrite=False):
    """Stage and publish the run directory; `make_figures(figures_dir)` draws the PNGs."""
    with staged_run_directory(out_dir, overwrite) as staging:
        (staging / "scenario.yaml").write_text(dump_scenario(scenario))
        write_signals(staging / "signals.npz", signals)
        write_metrics(staging / "metrics.json", metrics)
        make_figures(staging / "figures")
