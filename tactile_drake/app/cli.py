"""tactile-drake: run the paper experiments, inspect the models, calibrate the sensor.

Examples:
    tactile-drake models
    tactile-drake run transfer --out runs/transfer
    tactile-drake run transfer --set scene.object=wood_block
    tactile-drake calibrate --out /tmp/calibration.json
    tactile-drake sweep transfer-robustness --out runs/sweep --set trials=20

Exit status: 0 done; 2 bad input (a scenario field, a file or a run directory; one line
on stderr names it); 130 interrupted (Ctrl-C; nothing half-written is left); 1 a bug in
tactile-drake (one line says so; set TACTILE_DRAKE_TRACEBACK=1 to see the traceback).
"""

import argparse
import json
import os
import sys
import traceback
from pathlib import Path

from tactile_drake.errors import (RunDirectoryError, ScenarioError, SensorSetupError,
                                  SimulationDivergedError)
from tactile_drake.experiments.scenario import load_scenario
from tactile_drake.arm.kinematics import UnreachableError
from tactile_drake.runs.registry import EXPERIMENTS, get_experiment, reanalyze, run_experiment
from tactile_drake.experiments.run_directory import check_file_target, write_atomically

TRACEBACK_VARIABLE = "TACTILE_DRAKE_TRACEBACK"


def _add_scenario_arguments(parser, scenario_help="scenario YAML file"):
    parser.add_argument("--scenario", type=Path, help=scenario_help)
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        metavar="KEY=VALUE",
                        help="override one scenario field, e.g. scene.object=wood_block")


def _add_run_parser(subparsers):
    run = subparsers.add_parser(
        "run", help="run one experiment and write its run directory",
        description="Run one experiment headless and write DIR with scenario.yaml, "
                    "signals.npz, metrics.json and figures/.")
    run.add_argument("experiment", help="experiment name: " + ", ".join(EXPERIMENTS))
    run.add_argument("--out", type=Path, help="run directory (default runs/NAME)")
    _add_scenario_arguments(run)
    run.add_argument("--object", help="the object (scene.object), e.g. paper_box, "
                     "wood_block")
    run.add_argument("--overwrite", action="store_true",
                     help="replace an existing run directory (only one holding just a "
                          "run's files; any other directory is refused)")
    run.add_argument("--meshcat", action="store_true",
                     help="start Meshcat and show the run live")
    run.add_argument("--html", type=Path,
                     help="write a self-contained Meshcat replay to this HTML file")
    run.add_argument("--quiet", action="store_true", help="no progress line")
    return run


def cmd_run(args):
    experiment = get_experiment(args.experiment)
    if args.object is not None and not args.object.strip():
        raise ScenarioError("--object must name an object, e.g. paper_box (for no object "
                            "use --set scene.object='')")
    overrides = args.overrides + ([f"scene.object={args.object}"] if args.object else [])
    scenario = load_scenario(args.scenario, overrides, defaults=experiment.default_scenario())
    out_dir = args.out or Path("runs") / experiment.name
    result = run_experiment(experiment.name, scenario, out_dir, overwrite=args.overwrite,
                            meshcat=args.meshcat or None, html=args.html,
                            progress=not args.quiet)
    if result.html:
        print(f"replay: {result.html}")
    print(f"wrote {result.out_dir}/ (real-time factor "
          f"{result.metrics['real_time_factor']:.2f})")
    return 0


def cmd_sweep(args):
    from tactile_drake.sweep.execution import sweep_from_spec
    command = "tactile-drake " + " ".join(sys.argv[1:])
    table = sweep_from_spec(args.spec, args.out, args.overrides, workers=args.workers,
                            scheduler=args.scheduler, resume=args.resume,
                            keep_signals=args.keep_signals, progress=not args.quiet,
                            command=command, dashboard=args.dashboard)
    print(f"wrote {args.out}/ ({len(table)} rows: trials.parquet, summary.json, report.md)")
    return 0


def _add_sweep_parser(subparsers):
    sweep = subparsers.add_parser(
        "sweep", help="run a Monte Carlo sweep of an experiment on Dask",
        description="Draw the spec's trials, run each once per variant on Dask (a local "
                    "cluster of single-threaded worker processes, one per core, or an "
                    "existing cluster with --scheduler) and write DIR with trials.parquet, "
                    "summary.json and report.md. SPEC is a file or a shipped spec name: "
                    "transfer-robustness, robust-transfer, offset-limits, "
                    "weight-change-pours, exploration-profiles.")
    sweep.add_argument("spec", metavar="SPEC")
    sweep.add_argument("--out", type=Path, required=True, help="sweep directory")
    sweep.add_argument("--set", dest="overrides", action="append", default=[],
                       metavar="KEY=VALUE", help="override one spec field, e.g. trials=20 "
                       "or parameters.scene.object_yaw_deg.max=5")
    sweep.add_argument("--workers", type=int,
                       help="local worker processes, 1..256 (default: one per core)")
    sweep.add_argument("--scheduler", metavar="ADDRESS",
                       help="an existing Dask scheduler, tls://HOST:8786 (with Dask's TLS "
                            "configuration) or tcp://HOST:8786 (unauthenticated)")
    sweep.add_argument("--dashboard", action="store_true",
                       help="serve the local cluster's Dask dashboard on 127.0.0.1 and "
                            "print its address (default: no dashboard)")
    sweep.add_argument("--resume", action="store_true",
                       help="finish a sweep directory without redoing its done trials "
                            "(refused if its spec, scenario file, plugins or versions "
                            "changed)")
    sweep.add_argument("--keep-signals", action="store_true",
                       help="keep every trial's run directory under DIR/signals/")
    sweep.add_argument("--quiet", action="store_true", help="no progress bar")
    sweep.set_defaults(func=cmd_sweep, interrupted="the finished rows are kept in the "
                       "sweep directory; --resume finishes it")
    return sweep


def cmd_analyze(args):
    from tactile_drake.sweep.execution import is_sweep_directory, reanalyze_sweep
    if is_sweep_directory(args.run_dir):
        summary = reanalyze_sweep(args.run_dir)
        print(f"re-analysed sweep {args.run_dir}: {summary['rows']} rows")
        return 0
    metrics_file = args.run_dir / "metrics.json"
    try:
        before = json.loads(metrics_file.read_text())
    except (OSError, ValueError):
        before = {}  # reanalyze names what is wrong with it
    metrics = reanalyze(args.run_dir)
    changed = sorted(k for k in metrics if metrics[k] != before.get(k))
    print(f"re-analysed {args.run_dir}: {len(metrics)} metrics"
          + (f", changed: {', '.join(changed)}" if changed else ", none changed"))
    return 0


def _positive_int(text):
    """argparse type: an integer >= 1 (a bad one exits 2, naming the option)."""
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got '{text}'")
    return value


def cmd_reproduce(args):
    from tactile_drake.app.reproduce import reproduce
    reproduce(args.out, args.overwrite, progress=not args.quiet, workers=args.workers)
    return 0


def cmd_models(args):
    from tactile_drake.station.models_report import describe_models
    print(describe_models(load_scenario(args.scenario, args.overrides).station_config()))
    return 0


def cmd_calibrate(args):
    from tactile_drake.sensor.calibration import DEFAULT_PATH
    scenario = load_scenario(args.scenario, args.overrides, check_calibration=False)
    config = scenario.sensor
    out = args.out or Path(config.calibration_file or DEFAULT_PATH)
    check_file_target(out, "calibration file", make_folder=True)
    print(f"calibrating {config.make_layout().n_elements} elements of a "
          f"{config.dome_radius_m * 1e3:g} mm dome (known loads pressed on every element, "
          "images rendered and processed) ...", file=sys.stderr)
    calibration = config.calibrate(seed=args.seed)
    print(f"wrote {write_atomically(out, calibration.save, 'calibration file')}")
    return 0


def build_parser():
    parser = argparse.ArgumentParser(prog="tactile-drake", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.set_defaults(interrupted="nothing half-written is left")
    subparsers = parser.add_subparsers(dest="command", required=True)
    _add_run_parser(subparsers).set_defaults(func=cmd_run,
                                             interrupted="no run directory was written")
    _add_sweep_parser(subparsers)
    models = subparsers.add_parser(
        "models", help="print each model's joints, dofs and hydroelastic geometries")
    _add_scenario_arguments(models)
    models.set_defaults(func=cmd_models)
    reproduce = subparsers.add_parser(
        "reproduce", help="run every paper experiment and write report.md",
        description="Run every paper experiment into OUT/NAME and write OUT/report.md: "
                    "each experiment's figures and a table of what the paper states, "
                    "what the run measured, and whether it holds.")
    reproduce.add_argument("--out", type=Path, default=Path("runs/reproduce"))
    reproduce.add_argument("--overwrite", action="store_true")
    reproduce.add_argument("--quiet", action="store_true", help="no progress lines")
    reproduce.add_argument("--workers", type=_positive_int, default=os.cpu_count() or 1,
                           help="runs at once, each in its own process (default: one "
                                "per core; 1 runs them here, one after the other)")
    reproduce.set_defaults(func=cmd_reproduce)
    analyze = subparsers.add_parser(
        "analyze", help="recompute a run directory's metrics and figures from signals.npz",
        description="Recompute metrics.json and figures/ of RUN_DIR from its signals.npz "
                    "and scenario.yaml, without re-simulating; for a sweep directory, "
                    "rebuild its summary.json and report.md from its trial rows.")
    analyze.add_argument("run_dir", type=Path, metavar="RUN_DIR")
    analyze.set_defaults(func=cmd_analyze)
    calibrate = subparsers.add_parser(
        "calibrate", help="regenerate the sensor calibration (g, f of eq. 2)",
        description="Press every element with known loads, fit F_z = g(G) and "
                    "F_t = f(u), and write the calibration file the sensor loads; for "
                    "any dome radius in 5-20 mm (--set sensor.dome_radius_m=0.015), "
                    "then named in sensor.calibration_file.")
    _add_scenario_arguments(calibrate, "scenario YAML (its sensor part)")
    calibrate.add_argument("--out", type=Path,
                           help="file to write (default: sensor.calibration_file, or the "
                                "packaged tactile_drake/data/calibration.json)")
    calibrate.add_argument("--seed", type=int, default=0, help="read-noise seed")
    calibrate.set_defaults(func=cmd_calibrate)
    return parser


def main(argv=None):
    """The command line (argv None: this process's own arguments, as the program)."""
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (ScenarioError, SensorSetupError, RunDirectoryError, UnreachableError,
            SimulationDivergedError, FileNotFoundError) as e:
        print(f"tactile-drake: error: {' '.join(str(e).split())}", file=sys.stderr)
        return 2
    except OSError as e:  # a file the command reads or writes, named by the OS
        where = f"'{e.filename}': " if e.filename else ""
        print(f"tactile-drake: error: {where}{e.strerror or e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"\ntactile-drake: interrupted; {args.interrupted}", file=sys.stderr)
        if argv is None:
            # Everything is written or removed by now; the interpreter's teardown (Dask's
            # and Drake's modules) would take seconds more.
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(130)
        return 130
    except Exception as e:
        if os.environ.get(TRACEBACK_VARIABLE):
            traceback.print_exc()
        print(f"tactile-drake: internal error (a bug in tactile-drake, not your input): "
              f"{type(e).__name__}: {e}".splitlines()[0]
              + f" — set {TRACEBACK_VARIABLE}=1 for the traceback", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
