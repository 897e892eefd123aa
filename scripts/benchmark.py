"""Benchmark the simulation: real-time factor, microseconds per plant step and contact
faces per fingertip of the scripted squeeze-lift-release (station only), for several
plant time steps and fingertip mesh resolutions. Prints medians over repeats.

    python scripts/benchmark.py [--time-steps 0.001 0.005 0.01] [--hints 0.005 0.002]
                                [--repeats 3] [--object wood_block]
"""

import argparse
import statistics
import time

from tactile_drake.experiments import squeeze_demo
from tactile_drake.experiments.runner import simulate
from tactile_drake.scenario import load_scenario


def time_squeeze(scenario):
    """(wall seconds, summary) of one scripted squeeze run."""
    diagram, station, loggers, traj = squeeze_demo.build_squeeze_demo(scenario)

    def setup(context):
        squeeze_demo.set_initial_arm_state(diagram, station, context, traj.value(0.0)[:, 0])

    simulator, wall = simulate(diagram, scenario, setup, progress=False)
    return wall, squeeze_demo.summarize(station, loggers, simulator.get_context())


def bench_station(args):
    print(f"Scripted squeeze-lift-release of '{args.object}', {args.duration:g} s simulated, "
          f"median of {args.repeats} runs")
    print(f"{'time step':>10} {'mesh hint':>10} {'RTF':>8} {'us/step':>9} "
          f"{'faces/tip':>10} {'lift mm':>8}")
    for h in args.time_steps:
        for hint in args.hints:
            scenario = load_scenario(overrides=[
                f"plant_config.time_step={h}", f"fingertip.resolution_hint={hint}",
                f"scene.object={args.object}", f"duration_s={args.duration}"])
            runs = [time_squeeze(scenario) for _ in range(args.repeats)]
            wall = statistics.median(w for w, _ in runs)
            summary = runs[0][1]
            steps = args.duration / h
            print(f"{h * 1e3:8.1f}ms {hint * 1e3:8.1f}mm {args.duration / wall:8.2f} "
                  f"{wall / steps * 1e6:9.0f} "
                  f"{max(summary['max_hydroelastic_faces_per_fingertip']):10d} "
                  f"{summary['object_lift_mm']:8.1f}", flush=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--time-steps", type=float, nargs="+", default=[0.001, 0.005, 0.01])
    parser.add_argument("--hints", type=float, nargs="+", default=[0.005, 0.002])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--object", default="wood_block")
    parser.add_argument("--duration", type=float, default=10.0)
    args = parser.parse_args()
    start = time.perf_counter()
    bench_station(args)
    print(f"(benchmark took {time.perf_counter() - start:.0f} s)")


if __name__ == "__main__":
    main()
