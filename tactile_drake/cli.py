"""tactile-drake: run the paper experiments, inspect the models, calibrate the sensor.

Examples:
    tactile-drake models
    tactile-drake run demo --out runs/demo
    tactile-drake run demo --set scene.object=wood_block --set plant_config.time_step=0.01
"""

import argparse
import sys
from pathlib import Path

from tactile_drake.kinematics import UnreachableError
from tactile_drake.run_directory import RunDirectoryError, check_target
from tactile_drake.scenario import ScenarioError, load_scenario


def _experiments():
    """name -> (module with `run(scenario, meshcat, progress)`, scenario defaults)."""
    from tactile_drake.experiments import squeeze_demo, transfer
    return {"demo": squeeze_demo, "transfer": transfer}


def _add_run_parser(subparsers):
    run = subparsers.add_parser(
        "run", help="run one experiment and write its run directory",
        description="Run one experiment headless and write DIR with scenario.yaml, "
                    "signals.npz, metrics.json and figures/.")
    run.add_argument("experiment", help="experiment name: demo")
    run.add_argument("--out", type=Path, help="run directory (default runs/NAME)")
    run.add_argument("--scenario", type=Path, help="scenario YAML file")
    run.add_argument("--set", dest="overrides", action="append", default=[],
                     metavar="KEY=VALUE",
                     help="override one scenario field, e.g. scene.object=wood_block")
    run.add_argument("--overwrite", action="store_true",
                     help="replace an existing run directory")
    run.add_argument("--meshcat", action="store_true",
                     help="start Meshcat and show the run live")
    run.add_argument("--html", type=Path,
                     help="write a self-contained Meshcat replay to this HTML file")
    run.add_argument("--quiet", action="store_true", help="no progress line")
    return run


def cmd_run(args):
    experiments = _experiments()
    if args.experiment not in experiments:
        raise ScenarioError(f"unknown experiment '{args.experiment}'; valid: "
                            f"{', '.join(sorted(experiments))}")
    module = experiments[args.experiment]
    scenario = load_scenario(args.scenario, args.overrides)
    out_dir = args.out or Path("runs") / args.experiment
    check_target(out_dir, args.overwrite)
    meshcat = None
    if args.meshcat or args.html:
        from pydrake.geometry import StartMeshcat
        meshcat = StartMeshcat()
    signals, metrics, make_figures = module.run(scenario, meshcat, progress=not args.quiet)
    from tactile_drake.experiments.runner import write_run
    write_run(out_dir, scenario, signals, metrics, make_figures, args.overwrite)
    if args.html:
        args.html.write_text(meshcat.StaticHtml())
        print(f"replay: {args.html}")
    print(f"wrote {out_dir}/ (real-time factor {metrics['real_time_factor']:.2f})")
    return 0


def cmd_models(args):
    from tactile_drake.models_report import describe_models
    print(describe_models(load_scenario(args.scenario, args.overrides)))
    return 0


def build_parser():
    parser = argparse.ArgumentParser(prog="tactile-drake", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    subparsers = parser.add_subparsers(dest="command", required=True)
    _add_run_parser(subparsers).set_defaults(func=cmd_run)
    models = subparsers.add_parser(
        "models", help="print each model's joints, dofs and hydroelastic geometries")
    models.add_argument("--scenario", type=Path, help="scenario YAML file")
    models.add_argument("--set", dest="overrides", action="append", default=[],
                        metavar="KEY=VALUE")
    models.set_defaults(func=cmd_models)
    return parser


def main(argv=None):
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (ScenarioError, RunDirectoryError, UnreachableError, FileNotFoundError) as e:
        print(f"tactile-drake: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("\ntactile-drake: interrupted; no run directory was written", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
