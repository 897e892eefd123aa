"""`tactile-drake reproduce`: run every paper experiment into one directory and write
report.md — each experiment's figures and a table of what the paper states, what this
run measured, and whether it holds. Every number in the report is read from the runs'
metrics.json files."""

import concurrent.futures
import dataclasses as dc
import multiprocessing
import time
from pathlib import Path

from tactile_drake.analysis.run_data import load_run
from tactile_drake.experiments.scenario import load_scenario
from tactile_drake.runs.registry import check_run, get_experiment, run_experiment
from tactile_drake.experiments.run_directory import check_file_target, write_file


@dc.dataclass(frozen=True)
class Claim:
    statement: str  # what the paper states (or the issue holds us to)
    keys: tuple  # metrics.json keys shown as "measured" (dotted for nested ones)
    holds: object  # metrics -> bool; None for a line that is reported, not claimed


@dc.dataclass(frozen=True)
class Run:
    name: str  # run directory name
    experiment: str  # `tactile-drake run` name
    overrides: tuple
    source: str  # where in the seeds
    claims: tuple


def _le(key, limit):
    return lambda m: m.get(key) is not None and m[key] <= limit


def _at_every_concave_peak(key):
    """Holds at every concave peak, for both fingers (and there is one)."""
    return lambda m: bool(m[key]) and all(all(peak) for peak in m[key])


TRANSFER_CLAIMS = (
    Claim("grasped, moved and released without dropping or crushing the object",
          ("success", "lifted", "dropped", "released_on_ground"), lambda m: m["success"]),
    Claim("slip is toward +x_AG while lifting", ("first_slip_sign_x_AG_while_lifting",),
          lambda m: m["first_slip_sign_x_AG_while_lifting"] == 1),
    Claim("slip is toward -x_AG first when the object meets the ground",
          ("first_slip_sign_x_AG_at_ground_contact",),
          lambda m: m["first_slip_sign_x_AG_at_ground_contact"] == -1),
    Claim("released within 1 s of touching the ground, without knowing its height",
          ("ground_contact_time_s", "release_time_s", "release_delay_s"),
          lambda m: m["release_delay_s"] is not None and 0 <= m["release_delay_s"] <= 1.0),
    Claim("grip force never exceeds F2 = 1.8 N", ("peak_total_normal_force_N",),
          lambda m: max(m["peak_total_normal_force_N"]) <= 1.8),
)

RUNS = [
    Run("transfer-paper-box", "transfer", ("scene.object=paper_box",), "seed 000 Fig. 9",
        TRANSFER_CLAIMS + (Claim("the paper box is classified soft", ("stiffness_class",),
                                 lambda m: m["stiffness_class"] == "soft"),)),
    Run("transfer-wood-block", "transfer", ("scene.object=wood_block",),
        "seed 000 Fig. 10, seed 001 Fig. 10",
        TRANSFER_CLAIMS + (Claim("the wood block is classified hard", ("stiffness_class",),
                                 lambda m: m["stiffness_class"] == "hard"),)),
    Run("stiffness", "stiffness", (), "seed 001 Fig. 4, Table I", (
        Claim("aluminium block: steep normal-force rise, ΔF > 0.08 N, classified hard",
              ("objects.aluminium_block.delta_F_N", "objects.aluminium_block.stiffness_class"),
              lambda m: m["objects"]["aluminium_block"]["delta_F_N"] > 0.08
              and m["objects"]["aluminium_block"]["stiffness_class"] == "hard"),
        Claim("paper box: small normal-force rise, ΔF < 0.08 N, classified soft",
              ("objects.paper_box.delta_F_N", "objects.paper_box.stiffness_class"),
              lambda m: m["objects"]["paper_box"]["delta_F_N"] < 0.08
              and m["objects"]["paper_box"]["stiffness_class"] == "soft"),
    )),
    Run("weight-change", "weight-change", (), "seed 001 Fig. 6", (
        Claim("the cup does not fall as 60, 30, 20 ml are poured in", ("dropped",),
              lambda m: not m["dropped"]),
        Claim("the grip tightens after each pour", ("grip_tightened_after_every_pour",),
              lambda m: m["grip_tightened_after_every_pour"]),
        Claim("slip is detected at each pour", ("slip_detected_after_every_pour",),
              lambda m: m["slip_detected_after_every_pour"]),
        Claim("true slip while held stays within 2 mm (our bound)",
              ("max_slip_while_held_mm",), _le("max_slip_while_held_mm", 2.0)),
        Claim("grip force never exceeds F2 = 1.8 N", ("peak_total_normal_force_N",),
              lambda m: max(m["peak_total_normal_force_N"]) <= 1.8),
        Claim("a held object does not creep: <= 0.1 mm over 45 s at the heaviest load "
              "(our bound; its creep rate while the fingers are still, x 45 s)",
              ("creep_over_45_s_at_heaviest_load_mm",),
              _le("creep_over_45_s_at_heaviest_load_mm", 0.1)),
    )),
    Run("push-center", "push", ("push.where=center",), "seed 001 Fig. 7", (
        Claim("force at the centre: element displacements follow the force direction "
              "(mean deviation <= 15 deg)", ("mean_direction_deviation_deg",),
              _le("mean_direction_deviation_deg", 15.0)),
    )),
    Run("push-edge", "push", ("push.where=edge",), "seed 001 Fig. 8", (
        Claim("force at the edge: displacements follow the object's rotation "
              "(rotational coherence >= 0.8)", ("rotational_coherence",),
              lambda m: m["rotational_coherence"] >= 0.8),
    )),
    Run("exploration", "exploration", (), "seed 002 Fig. 7", (
        Claim("the finger position traces the contour (rms error <= 0.5 mm)",
              ("contour_rms_error_mm", "contour_max_error_mm", "explored_length_mm"),
              _le("contour_rms_error_mm", 0.5)),
        Claim("the normal force stays mostly between F1 = 0.08 N and F2 = 0.2 N",
              ("share_in_band_measured", "share_in_band_true"),
              lambda m: min(m["share_in_band_measured"]) >= 0.75),
        # Every 100 ms sample of the slide: a single lost sample is lost touch.
        Claim("contact is kept along the whole explored length (every 100 ms sample: "
              "some element's measured F_z > 5 mN)",
              ("share_in_contact_measured", "share_in_contact_true", "stop_engaged_s_mm"),
              lambda m: min(m["share_in_contact_measured"]) == 1.0),
        Claim("the representative (largest-force) element changes at the concave part",
              ("representative_element_changes_at_concave",),
              _at_every_concave_peak("representative_element_changes_at_concave")),
        Claim("the elements measuring higher values alternate at the concave part, the "
              "contact point changing side: read as the largest-force element of the "
              "first ring (20° around the pole) changing, "
              "and the force-weighted contact angle changing sign",
              ("ring1_representative_element_changes_at_concave",
               "contact_side_flips_at_concave"),
              lambda m: _at_every_concave_peak(
                  "ring1_representative_element_changes_at_concave")(m)
              and _at_every_concave_peak("contact_side_flips_at_concave")(m)),
        Claim("reported only: the force at the concave peak is higher than before it "
              "(seed 002 observed it; largest element's mean and max over the quarter "
              "period at vs before the peak)",
              ("concave_peak_force_higher_than_before",), None),
    )),
]


def metric(metrics, dotted):
    """metrics['a']['b'] for 'a.b' (None when absent)."""
    value = metrics
    for part in dotted.split("."):
        if not isinstance(value, dict) or part not in value:
            return None
        value = value[part]
    return value


def _format(value):
    if isinstance(value, float):
        return f"{value:.3g}"
    if isinstance(value, list):
        return "[" + ", ".join(_format(v) for v in value) + "]"
    return str(value)


def _verdict(claim, metrics):
    """'yes', '**no**' (also when its metrics are missing), or 'reported'."""
    if claim.holds is None:
        return "reported"
    try:
        return "yes" if claim.holds(metrics) else "**no**"
    except (KeyError, TypeError):
        return "**no**"


def report_markdown(out_dir, runs, results):
    lines = ["# tactile_drake: reproduction of Yussof, Ohka et al.", "",
             "Every number below is read from the runs' `metrics.json`.", "",
             "| run | source | paper states | measured | holds |", "|---|---|---|---|---|"]
    for run in runs:
        metrics = results[run.name]
        for claim in run.claims:
            measured = "; ".join(f"{k} = {_format(metric(metrics, k))}" for k in claim.keys)
            lines.append(f"| {run.name} | {run.source} | {claim.statement} | {measured} | "
                         f"{_verdict(claim, metrics)} |")
    for run in runs:
        metrics = results[run.name]
        lines += ["", f"## {run.name} ({run.source})", "",
                  f"`tactile-drake run {run.experiment} "
                  + " ".join(f"--set {o}" for o in run.overrides) + "` — "
                  f"simulated {metrics.get('sim_time_s')} s in {metrics.get('wall_time_s')} s "
                  f"(real-time factor {metrics.get('real_time_factor')})", ""]
        for png in sorted((out_dir / run.name / "figures").glob("*.png")):
            lines.append(f"![{png.stem}]({run.name}/figures/{png.name})")
    return "\n".join(lines) + "\n"


def _run_one(experiment, overrides, out_dir, overwrite, progress):
    """One run, as `tactile-drake run` makes it (in a worker process: the scenario is
    rebuilt from the overrides, which pickle where the claims do not)."""
    scenario = load_scenario(overrides=overrides,
                             defaults=get_experiment(experiment).default_scenario())
    result = run_experiment(experiment, scenario, out_dir, overwrite=overwrite,
                            progress=progress)
    return result.metrics["real_time_factor"]


def plant_step_count(experiment, scenario):
    """The plant steps a run takes at most (to its duration_s): its cost, a step costing
    about the same in every experiment."""
    return experiment.simulated_time_s(scenario) / scenario.plant_config.time_step


def reproduce(out_dir, overwrite=False, progress=True, runs=None, workers=1):
    """Run each experiment into out_dir/NAME (as `tactile-drake run` does: the same
    `run_experiment`), then write out_dir/report.md. Every scenario and run directory is
    checked before the first run starts; a failing run raises its own error. With
    workers > 1 the runs share that many processes (spawned: each builds its own
    diagrams), the most plant steps first (what a run costs: the weight change's 85 s
    on its 4 ms plant outlast the exploration's 519 s at 25 ms); a run's progress lines
    are then left out."""
    out_dir = Path(out_dir)
    runs = RUNS if runs is None else runs
    report = out_dir / "report.md"
    check_file_target(report, "report", make_folder=True)
    plant_steps = {}
    for run in runs:
        experiment = get_experiment(run.experiment)
        scenario = load_scenario(overrides=run.overrides,
                                 defaults=experiment.default_scenario())
        check_run(run.experiment, scenario, out_dir / run.name, overwrite=overwrite)
        plant_steps[run.name] = plant_step_count(experiment, scenario)
    start = time.perf_counter()

    def done(run, real_time_factor):
        print(f"[{time.perf_counter() - start:6.0f} s] wrote {out_dir / run.name}/ "
              f"(real-time factor {real_time_factor:.2f})", flush=True)

    if workers <= 1:
        for run in runs:
            print(f"[{time.perf_counter() - start:6.0f} s] {run.name}", flush=True)
            done(run, _run_one(run.experiment, run.overrides, out_dir / run.name,
                               overwrite, progress))
    else:
        with concurrent.futures.ProcessPoolExecutor(
                max_workers=min(workers, len(runs)),
                mp_context=multiprocessing.get_context("spawn")) as pool:
            futures = {pool.submit(_run_one, run.experiment, run.overrides,
                                   out_dir / run.name, overwrite, False): run
                       for run in sorted(runs, key=lambda r: -plant_steps[r.name])}
            for future in concurrent.futures.as_completed(futures):
                done(futures[future], future.result())
    # Read back as written (checked whole), in the report's order.
    results = {run.name: load_run(out_dir / run.name).metrics for run in runs}
    write_file(report, report_markdown(out_dir, runs, results), "report")
    print(f"wrote {report} ({time.perf_counter() - start:.0f} s)")
    return results
