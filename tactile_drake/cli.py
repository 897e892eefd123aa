"""tactile-drake: run the paper experiments, inspect the models, calibrate the sensor.

Examples:
    tactile-drake models
    tactile-drake run transfer --out runs/transfer
    tactile-drake run transfer --set scene.object=wood_block
    tactile-drake calibrate --out /tmp/calibration.json
"""

import argparse
import sys
from pathlib import Path

from tactile_drake.kinematics import UnreachableError
from tactile_drake.run_directory import RunDirectoryError, check_target
from tactile_drake.scenario import ScenarioError, load_scenario


def _experiments():
    """name -> (module with `run(scenario, meshcat, progress)`, scenario defaults)."""
    from tactile_drake.experiments import (exploration, push, squeeze_demo, stiffness,
                                           transfer, weight_change)
    return {"demo": squeeze_demo, "transfer": transfer, "exploration": exploration,
            "stiffness": stiffness, "weight-change": weight_change, "push": push}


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
    run.add_argument("experiment", help="experiment name: "
                     "transfer, stiffness, weight-change, push, exploration, demo")
    run.add_argument("--out", type=Path, help="run directory (default runs/NAME)")
    _add_scenario_arguments(run)
    run.add_argument("--object", help="the object (scene.object), e.g. paper_box, "
                     "wood_block")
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
    overrides = args.overrides + ([f"scene.object={args.object}"] if args.object else [])
    scenario = load_scenario(args.scenario, overrides, defaults=module.default_scenario())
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


def cmd_analyze(args):
    """Recompute metrics and figures of a run directory from its signals.npz."""
    import json

    import numpy as np

    from tactile_drake.run_directory import write_metrics
    run_dir = args.run_dir
    for name in ("scenario.yaml", "signals.npz", "metrics.json"):
        if not (run_dir / name).is_file():
            raise RunDirectoryError(f"'{run_dir}' is not a complete run directory: "
                                    f"{name} is missing")
    old = json.loads((run_dir / "metrics.json").read_text())
    experiments = _experiments()
    if old.get("experiment") not in experiments:
        raise RunDirectoryError(f"{run_dir / 'metrics.json'}: unknown experiment "
                                f"{old.get('experiment')!r}")
    scenario = load_scenario(run_dir / "scenario.yaml")
    with np.load(run_dir / "signals.npz") as data:
        signals = {k: data[k] for k in data.files}
    metrics, make_figures = experiments[old["experiment"]].analyze(signals, scenario)
    # Wall time is a property of the run, not of its signals: keep the recorded timing.
    timing = {k: old[k] for k in ("sim_time_s", "wall_time_s", "real_time_factor")
              if k in old}
    metrics = {**metrics, **timing}
    (run_dir / "figures").mkdir(exist_ok=True)
    make_figures(run_dir / "figures")
    write_metrics(run_dir / "metrics.json", metrics)
    changed = sorted(k for k in metrics if metrics[k] != old.get(k))
    print(f"re-analysed {run_dir}: {len(metrics)} metrics"
          + (f", changed: {', '.join(changed)}" if changed else ", none changed"))
    return 0


def cmd_reproduce(args):
    from tactile_drake.reproduce import reproduce
    reproduce(args.out, args.overwrite, progress=not args.quiet)
    return 0


def cmd_models(args):
    from tactile_drake.models_report import describe_models
    print(describe_models(load_scenario(args.scenario, args.overrides)))
    return 0


def cmd_calibrate(args):
    from tactile_drake.sensor.calibration import DEFAULT_PATH, run_calibration
    scenario = load_scenario(args.scenario, args.overrides, check_calibration=False)
    config = scenario.sensor
    layout, optics = config.make_layout(), config.make_optics()
    out = args.out or Path(config.calibration_file or DEFAULT_PATH)
    print(f"calibrating {layout.n_elements} elements (known loads pressed on every "
          "element, images rendered and processed) ...", file=sys.stderr)
    calibration = run_calibration(optics=optics, seed=args.seed, layout=layout)
    print(f"wrote {calibration.save(out)}")
    return 0


def build_parser():
    parser = argparse.ArgumentParser(prog="tactile-drake", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    subparsers = parser.add_subparsers(dest="command", required=True)
    _add_run_parser(subparsers).set_defaults(func=cmd_run)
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
    reproduce.set_defaults(func=cmd_reproduce)
    analyze = subparsers.add_parser(
        "analyze", help="recompute a run directory's metrics and figures from signals.npz",
        description="Recompute metrics.json and figures/ of RUN_DIR from its signals.npz "
                    "and scenario.yaml, without re-simulating.")
    analyze.add_argument("run_dir", type=Path, metavar="RUN_DIR")
    analyze.set_defaults(func=cmd_analyze)
    calibrate = subparsers.add_parser(
        "calibrate", help="regenerate the sensor calibration (g, f of eq. 2)",
        description="Press every element with known loads, fit F_z = g(G) and "
                    "F_t = f(u), and write the calibration file the sensor loads.")
    _add_scenario_arguments(calibrate, "scenario YAML (its sensor part)")
    calibrate.add_argument("--out", type=Path,
                           help="file to write (default: sensor.calibration_file, or the "
                                "packaged tactile_drake/data/calibration.json)")
    calibrate.add_argument("--seed", type=int, default=0, help="read-noise seed")
    calibrate.set_defaults(func=cmd_calibrate)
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
