"""Benchmarks (medians over repeats; run on an otherwise idle machine, e.g. pinned to
one core with `taskset -c 1 python scripts/benchmark.py`):

  station   the scripted squeeze-lift-release with the station alone: real-time factor,
            microseconds per plant step and contact faces per fingertip, for several plant
            time steps and fingertip mesh resolutions;
  sensor    one fingertip sample: the image pipeline (render + processing + calibration)
            at 41, 164 and 656 elements, and the whole sample from Drake's contact
            results at 41 elements;
  transfer  the 120 s transfer runs: whole-diagram real-time factor (target >= 30), our
            own Python systems' cost per simulated second (target <= 10 ms), per system,
            the median cost of a sensor sample in contact inside the simulation, the
            station alone replaying the same recorded arm motion (the floor), and the
            whole loop replaying it with our callbacks idle (Drake's part of our systems:
            what is left for our Python at RTF 30);
  exploration  the exploration's real-time factor (target >= 20), our Python systems'
            cost per simulated second in it, per system, and its two floors, as transfer
            (not in the default set);
  weight-change  the weight change, as transfer: its one run bounds `reproduce` from
            below (its RTF target fits it into 40 s; not in the default set);
  reproduce the whole `tactile-drake reproduce` wall time (target <= 40 s), each run's
            and the least any schedule on the workers could take (not in the default
            set);
  experiments  exploration, then reproduce;
  hold      the plant alone with the fingers open vs closed on each object: what the
            dome-object hydroelastic contact costs per step (not in the default set);
  sweep     the same sweep trials (transfers of --duration s) on 1 and 2 local Dask
            workers: throughput ratio and per-trial overhead (not in the default set).

    python scripts/benchmark.py [station sensor transfer experiments exploration
                                 weight-change reproduce hold sweep] [--repeats 3] ...
"""

import argparse
import contextlib
import dataclasses as dc
import os
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial
from pydrake.systems.framework import DiagramBuilder

from tactile_drake.arm import geometry as geo
from tactile_drake.station.contact_summary import dome_contact_summary
from tactile_drake.control.arm_interface import ArmInterface
from tactile_drake.experiments import exploration, squeeze_demo, transfer, weight_change
from tactile_drake.experiments.grasp_loop import (add_grasp_systems, initial_arm_positions,
                                                  simulate_grasp)
from tactile_drake.experiments.runner import log_as_read, simulate_diagram
from tactile_drake.experiments.scenario import load_scenario
from tactile_drake.arm.kinematics import joint_targets
from tactile_drake.station.objects import OBJECTS
from benchmarking.profiling import idle_callbacks, timed_callbacks
from benchmarking.sensor_bench import time_measure
from tactile_drake.sensor.config import SensorConfig
from tactile_drake.sensor.system import OpticalTactileSensor, add_sensor
from tactile_drake.station.builder import AddStation, MakeStation
from tactile_drake.station.config import press_rig_config


REPRODUCE_TARGET_S = 40


def _verdict(holds):
    return "holds" if holds else "not met"


def time_squeeze(scenario, with_sensors=False):
    """(wall seconds, summary) of one scripted squeeze run."""
    diagram, station, loggers, traj = squeeze_demo.build_squeeze_demo(
        scenario, with_sensors=with_sensors)

    def setup(context):
        squeeze_demo.set_initial_arm_state(diagram, station, context, traj.value(0.0)[:, 0])

    simulator, timing = simulate_diagram(diagram, scenario, setup, progress=False)
    return timing.wall_time_s, squeeze_demo.summarize(scenario, loggers,
                                                      simulator.get_context())


def bench_station(args):
    print("Station: ", end="")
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


def bench_sensor(args):
    print("\nSensor: one fingertip sample")
    for n in (41, 164, 656):
        median = time_measure(n, repeats=100, loaded_fraction=1.0)
        print(f"  image pipeline, {n:4d} elements all loaded: {median * 1e3:6.3f} ms")
    # The whole sample from the plant's contact results: the dome pressed with 1 N.
    builder = DiagramBuilder()
    station = AddStation(builder, press_rig_config("wood_block"))
    sensor = add_sensor(builder, station, "rig_sensor", SensorConfig())
    builder.ExportInput(station.plant.get_actuation_input_port(station.press_rig), "u")
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    diagram.GetInputPort("u").FixValue(context, [0.0, 0.0, -1.0, 0.0])
    simulator.AdvanceTo(1.0)
    plant_context = station.plant.GetMyContextFromRoot(context)
    results = station.plant.get_contact_results_output_port().Eval(plant_context)
    X_WS = station.sensor_frames["rig_sensor"].CalcPoseInWorld(plant_context)
    previous = None
    times = []
    for k in range(200):
        start = time.perf_counter()
        _, truth, measured = sensor.sample(results, X_WS, previous, k)
        times.append(time.perf_counter() - start)
        previous = measured["centroid_mm"]
    loaded = int((truth["loads_E"][:, 2] > 0).sum())
    sample_ms = statistics.median(times) * 1e3
    print(f"  whole sample from Drake contact, 41 elements ({loaded} loaded, 1 N press): "
          f"{sample_ms:6.3f} ms  (target <= 0.25 ms: "
          f"{'holds' if sample_ms <= 0.25 else 'not met'})")
    scenario = load_scenario(overrides=[f"scene.object={args.object}",
                                        f"duration_s={args.duration}"])
    for with_sensors in (False, True):
        wall = statistics.median(time_squeeze(scenario, with_sensors)[0]
                                 for _ in range(args.repeats))
        print(f"  scripted squeeze {'with' if with_sensors else 'without':7s} both sensors: "
              f"RTF {args.duration / wall:6.2f}")


@contextlib.contextmanager
def timed_sensor_samples():
    """Yield a list filled with the wall time (s) of every sensor sample taken inside
    the block from a dome's contacts to its measured forces (OpticalTactileSensor._sample,
    which runs only for a dome in contact: what `sensor` times warm, here inside the
    simulation, where the plant's steps between samples leave Python's caches cold)."""
    durations = []
    sample = OpticalTactileSensor._sample

    def timed(self, *args):
        start = time.perf_counter()
        try:
            return sample(self, *args)
        finally:
            durations.append(time.perf_counter() - start)

    OpticalTactileSensor._sample = timed
    try:
        yield durations
    finally:
        OpticalTactileSensor._sample = sample


def no_events(station):
    return ()


def replay_plant_only(build, scenario, times, desired_states, initial_q, events=no_events):
    """Wall seconds of the station alone driven by a recorded arm desired-state
    trajectory (zero-order hold): the experiment's diagram (`build(builder)` ->
    (station, systems, loggers)) with all but its plant and scene graph removed, so the
    same scene and motion with none of our Python systems: the floor of what the whole
    diagram can cost. `events(station)`: the run's simulation events (the pours)."""
    builder = DiagramBuilder()
    station, _, _ = build(builder)
    for system in builder.GetSystems():
        if system.get_name() not in ("plant", "scene_graph"):
            builder.RemoveSystem(system)
    source = builder.AddSystem(TrajectorySource(
        PiecewisePolynomial.ZeroOrderHold(times, desired_states.T)))
    builder.Connect(source.get_output_port(),
                    station.plant.get_desired_state_input_port(station.arm))
    return simulate_grasp(builder.Build(), station, {}, scenario, progress=False,
                          events=events(station), q0=initial_q)[1].wall_time_s


def replay_idle_loop(build, scenario, desired_states, initial_q, period, events=no_events):
    """Wall seconds of the whole loop (`build`) with our callbacks idle
    (profiling.idle_callbacks) but the IK interface's, which writes the recorded desired
    state (its update every `period` s): the plant moves as in the run, and our systems
    cost only Drake's part of them (their events, ports, loggers, the calls into Python).
    The floor under our Python."""
    def replay(self, context, discrete_state):
        # The update at t_k writes what the plant steps on at t_(k+1), which the
        # desired-state log holds at t_(k+1) (a discrete output is logged one tick late).
        k = min(round(context.get_time() / period) + 1, len(desired_states) - 1)
        discrete_state.get_mutable_vector(0).SetFromVector(desired_states[k])

    with idle_callbacks({(ArmInterface, "_update"): replay}):
        builder = DiagramBuilder()
        station, _, loggers = build(builder)
        diagram = builder.Build()
    return simulate_grasp(diagram, station, loggers, scenario, progress=False,
                          events=events(station), q0=initial_q)[1].wall_time_s


@dc.dataclass
class Measured:
    """One run and its replays: wall seconds of the whole diagram, of the plant alone and
    of the loop with our callbacks idle; our callbacks' seconds by name; the in-contact
    sensor samples' seconds."""
    wall: float
    plant_alone: float
    idle: float
    callbacks: dict
    samples: list


def measure(build, scenario, initial_q, period, events=no_events):
    """Run the experiment `build` makes (its IK interface updating every `period` s;
    `events(station)`, its simulation events), timing our callbacks and sensor samples,
    then replay its arm motion with the plant alone and through the idle loop."""
    with timed_callbacks() as totals, timed_sensor_samples() as durations:
        builder = DiagramBuilder()
        station, systems, loggers = build(builder)
        port = systems["arm_interface"].GetOutputPort("desired_state")
        # As read: each sample what the plant steps on at its time stamp.
        loggers["desired_state"] = log_as_read(builder, port, period)
        diagram = builder.Build()
        durations.clear()  # the sensors' own no-contact sample at construction
        signals, timing = simulate_grasp(diagram, station, loggers, scenario,
                                         progress=False, events=events(station),
                                         q0=initial_q)
    desired = signals["desired_state"]
    return Measured(timing.wall_time_s,
                    replay_plant_only(build, scenario, signals["desired_state.t"], desired,
                                      initial_q, events),
                    replay_idle_loop(build, scenario, desired, initial_q, period, events),
                    dict(totals), list(durations))


def _print_per_system(totals, sim):
    """Our systems' callbacks (s in all) in ms per simulated second, largest first."""
    for key, seconds in sorted(totals.items(), key=lambda kv: -kv[1])[:8]:
        print(f"      {key:38s} {seconds / sim * 1e3:7.2f} ms per sim s")


def print_measured(label, sim, runs, rtf_target):
    """Medians over `runs` (Measured) of `sim` simulated seconds, against RTF rtf_target
    and our Python <= 10 ms per simulated second."""
    walls = [r.wall for r in runs]
    pythons = [sum(r.callbacks.values()) for r in runs]
    rtf = sim / statistics.median(walls)
    floor_rtf = sim / statistics.median(r.plant_alone for r in runs)
    idle = statistics.median(r.idle for r in runs)
    drake_part = statistics.median(r.idle - r.plant_alone for r in runs)  # paired
    python_ms = statistics.median(pythons) / sim * 1e3
    print(f"  {label:12s} {sim:g} s simulated: RTF {rtf:6.2f} (target >= {rtf_target}: "
          f"{_verdict(rtf >= rtf_target)}); plant alone RTF {floor_rtf:6.2f}, whole / "
          f"plant-alone wall {floor_rtf / rtf:4.2f}x")
    print(f"  {'':12s} our systems idle (Drake's part of them alone): RTF "
          f"{sim / idle:6.2f}, {drake_part / sim * 1e3:5.2f} ms per sim s above the plant "
          f"alone; RTF {rtf_target} leaves our Python "
          f"{(sim / rtf_target - idle) / sim * 1e3:5.2f} ms per sim s")
    print(f"  {'':12s} our Python {python_ms:6.2f} ms per sim s (target <= 10: "
          f"{_verdict(python_ms <= 10)}), "
          f"{statistics.median(p / w for p, w in zip(pythons, walls)) * 100:4.1f} % of "
          "wall time (the last run's by system:)")
    _print_per_system(runs[-1].callbacks, sim)
    samples = [d for r in runs for d in r.samples]
    if samples:  # none when nothing touched a dome
        print(f"  {'':12s} a sensor sample in contact, contacts to measured forces, in "
              f"the simulation: median {statistics.median(samples) * 1e3:5.3f} ms of "
              f"{len(samples)} (`sensor` times it warm)")


def bench_transfer(args):
    print(f"\nTransfer (medians of {args.repeats} runs): whole diagram, our Python systems, "
          "the plant alone and the loop with our callbacks idle replaying the same arm "
          "motion")
    for obj in args.objects:
        # The papers' 120 s, run to the end (no monitor): the workload the targets name.
        scenario = load_scenario(overrides=[f"scene.object={obj}", "duration_s=120",
                                            *args.set],
                                 defaults=transfer.default_scenario())
        runs = [measure(lambda builder: add_grasp_systems(builder, scenario), scenario,
                        initial_arm_positions(scenario), scenario.finger_controller.period)
                for _ in range(args.repeats)]
        print_measured(obj, scenario.duration_s, runs, 30)


def bench_exploration(args):
    """Exploration RTF (target >= 20), our Python systems' cost in it, and its floors."""
    scenario = exploration.default_scenario()
    print(f"\nExploration (medians of {args.repeats} runs), as transfer")
    with tempfile.TemporaryDirectory() as directory:
        runs = [measure(lambda builder: exploration.add_exploration_systems(
                            builder, scenario, directory),
                        scenario, exploration.initial_arm_positions(scenario),
                        scenario.exploration.controller.period)
                for _ in range(args.repeats)]
    print_measured("exploration", scenario.duration_s, runs, 20)


def bench_weight_change(args):
    """The weight change (its pours included), as transfer: `reproduce` cannot take less
    than its one run, so its RTF target is the one that fits that run into 40 s."""
    scenario = weight_change.default_scenario()
    print(f"\nWeight change (medians of {args.repeats} runs), as transfer")
    runs = [measure(lambda builder: add_grasp_systems(builder, scenario), scenario,
                    initial_arm_positions(scenario), scenario.finger_controller.period,
                    lambda station: weight_change.pour_events(scenario, station))
            for _ in range(args.repeats)]
    print_measured("weight change", scenario.duration_s, runs,
                   round(scenario.duration_s / REPRODUCE_TARGET_S, 2))
    print(f"  {'':12s} the plant alone takes "
          f"{statistics.median(r.plant_alone for r in runs):5.1f} s of reproduce's "
          f"{REPRODUCE_TARGET_S} s")


def bench_reproduce(args):
    """The whole `reproduce` wall time (target <= 40 s), and each run's: no schedule on
    W workers takes less than the longest run or the sum of all over W."""
    from tactile_drake.app.reproduce import reproduce
    workers = os.cpu_count() or 1
    with tempfile.TemporaryDirectory() as root:
        start = time.perf_counter()
        results = reproduce(Path(root) / "reproduce", progress=False, workers=workers)
        wall = time.perf_counter() - start
    walls = {name: metrics["wall_time_s"] for name, metrics in results.items()}
    print(f"\nreproduce {wall:6.1f} s on {workers} workers (target <= "
          f"{REPRODUCE_TARGET_S} s: {_verdict(wall <= REPRODUCE_TARGET_S)})")
    for name, seconds in sorted(walls.items(), key=lambda kv: -kv[1]):
        print(f"      {name:24s} {seconds:6.1f} s")
    total = sum(walls.values())
    print(f"  the runs' simulations {total:.1f} s in all, the longest "
          f"{max(walls.values()):.1f} s: no schedule on {workers} workers takes less than "
          f"{max(max(walls.values()), total / workers):.1f} s")


def bench_experiments(args):
    """exploration, then reproduce."""
    bench_exploration(args)
    bench_reproduce(args)


def bench_hold(args):
    print("\nHold: the station's plant alone, the hand at the transfer's grasping point, "
          "fingers open vs closed on the object (1 s settle, 5 s timed)")
    print(f"{'object':>12} {'mesh hint':>10} {'open us/step':>13} {'held us/step':>13} "
          f"{'faces/dome':>11}")
    for obj in args.objects:
        for hint in args.hints:
            scenario = load_scenario(overrides=[f"scene.object={obj}",
                                                f"fingertip.resolution_hint={hint}"],
                                     defaults=transfer.default_scenario())
            diagram, station = MakeStation(scenario.station_config())
            p_AG = np.array(scenario.arm_trajectory.p_AG_grasp)
            half_width = OBJECTS[obj].half_width + geo.DOME_RADIUS - 0.3e-3
            row = []
            for x in (scenario.finger_controller.initial_fingertip_x_FG[0], half_width):
                simulator = Simulator(diagram)
                context = simulator.get_mutable_context()
                q = joint_targets(p_AG, x, x)
                diagram.GetInputPort("arm.desired_state").FixValue(
                    context, np.concatenate([q, 0 * q]))
                plant_context = station.plant.GetMyMutableContextFromRoot(context)
                station.plant.SetPositions(plant_context, station.arm, q)
                simulator.AdvanceTo(1.0)
                start = time.perf_counter()
                simulator.AdvanceTo(6.0)
                row.append((time.perf_counter() - start) / 5.0
                           * scenario.plant_config.time_step * 1e6)
            results = station.plant.get_contact_results_output_port().Eval(plant_context)
            faces = [int(dome_contact_summary(results, station.dome_geometry_ids[name])[3])
                     for name in geo.SENSOR_NAMES]
            print(f"{obj:>12} {hint * 1e3:8.1f}mm {row[0]:13.0f} {row[1]:13.0f} "
                  f"{str(faces):>11}")


def bench_sweep(args):
    """The same sweep trials with 1 and 2 local workers: throughput ratio (target >= 1.8x)
    and the median per-trial overhead beyond the simulation (target <= 1 s)."""
    from tactile_drake.sweep.execution import run_sweep
    from tactile_drake.sweep.spec import load_spec
    with tempfile.TemporaryDirectory() as root:
        spec_path = Path(root) / "spec.yaml"
        spec_path.write_text(f"""
experiment: transfer
trials: {args.sweep_trials}
overrides: ["duration_s={args.duration:g}"]
parameters:
  scene.object: !Choice {{values: [paper_box, wood_block]}}
  scene.object_yaw_deg: !Uniform {{min: -15, max: 15}}
variants:
  default: []
""")
        spec = load_spec(spec_path)
        walls, overheads = {}, []
        for workers in (1, 2):
            start = time.perf_counter()
            table = run_sweep(spec, Path(root) / f"w{workers}", workers=workers,
                              progress=False)
            walls[workers] = time.perf_counter() - start
            overheads += list(table["overhead_s"])
    ratio = walls[1] / walls[2]
    overhead = statistics.median(overheads)
    print(f"Sweep: {args.sweep_trials} transfers of {args.duration:g} s, cluster start "
          f"included: 1 worker {walls[1]:.1f} s, 2 workers {walls[2]:.1f} s")
    print(f"  throughput 2 vs 1 workers: {ratio:.2f}x (target >= 1.8x: "
          f"{'holds' if ratio >= 1.8 else 'not met'})")
    print(f"  per-trial overhead beyond simulation, median: {overhead:.2f} s (target <= 1 s: "
          f"{'holds' if overhead <= 1.0 else 'not met'})")


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("which", nargs="*", default=["station", "sensor", "transfer"],
                        choices=["station", "sensor", "transfer", "experiments",
                                 "exploration", "weight-change", "reproduce", "hold",
                                 "sweep"])
    parser.add_argument("--sweep-trials", type=int, default=8)
    parser.add_argument("--objects", nargs="+", default=["paper_box", "wood_block"])
    parser.add_argument("--time-steps", type=float, nargs="+", default=[0.001, 0.005, 0.01])
    parser.add_argument("--hints", type=float, nargs="+", default=[0.005, 0.002])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--object", default="wood_block")
    parser.add_argument("--duration", type=float, default=10.0)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="a scenario override for the transfer runs, e.g. "
                             "plant_config.time_step=0.01 (repeatable)")
    args = parser.parse_args()
    start = time.perf_counter()
    for which in args.which:
        {"station": bench_station, "sensor": bench_sensor, "transfer": bench_transfer,
         "experiments": bench_experiments, "exploration": bench_exploration,
         "weight-change": bench_weight_change, "reproduce": bench_reproduce,
         "hold": bench_hold,
         "sweep": bench_sweep}[which](args)
    print(f"(benchmark took {time.perf_counter() - start:.0f} s)")


if __name__ == "__main__":
    main()
