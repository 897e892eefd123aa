from tactile_drake.experiments.scenario import load_scenario
from tactile_drake.runs.registry import EXPERIMENTS, get_experiment
from tactile_drake.app.reproduce import RUNS, Claim, Run, _verdict, plant_step_count, reproduce


def test_reproduce_writes_a_report_with_every_run_and_claim(tmp_path):
    runs = [Run("demo-wood", "demo", ("scene.object=wood_block", "duration_s=4.0"),
                "station smoke test",
                (Claim("the object is lifted", ("object_lift_mm",),
                       lambda m: m["object_lift_mm"] > 5),
                 Claim("an impossible claim", ("object_lift_mm",),
                       lambda m: m["object_lift_mm"] > 1e6),
                 Claim("a reported line", ("object_lift_mm",), None)))]
    results = reproduce(tmp_path, progress=False, runs=runs)
    report = (tmp_path / "report.md").read_text()
    assert "| demo-wood | station smoke test | the object is lifted |" in report
    assert "| yes |" in report and "| **no** |" in report
    assert "| a reported line | object_lift_mm = " in report and "| reported |" in report
    assert "![squeeze_demo](demo-wood/figures/squeeze_demo.png)" in report
    assert results["demo-wood"]["object_lift_mm"] > 5


def test_reproduce_runs_in_worker_processes_as_it_does_here(tmp_path):
    """Two runs on two spawned workers: each written whole, the report in RUNS' order
    whichever finished first, the metrics those of the run made here (the demo draws no
    noise, so equal but for the timing)."""
    runs = [Run(name, "demo", ("scene.object=wood_block", f"duration_s={duration}"),
                "station smoke test", (Claim("a reported line", ("object_lift_mm",), None),))
            for name, duration in (("short", 1.0), ("long", 2.0))]
    results = reproduce(tmp_path / "parallel", progress=False, runs=runs, workers=2)
    alone = reproduce(tmp_path / "here", progress=False, runs=runs[:1], workers=1)
    report = (tmp_path / "parallel" / "report.md").read_text()
    assert report.index("## short") < report.index("## long")
    timing = {"wall_time_s", "real_time_factor"}
    assert ({k: v for k, v in results["short"].items() if k not in timing}
            == {k: v for k, v in alone["short"].items() if k not in timing})
    assert results["long"]["sim_time_s"] == 2.0


def test_every_paper_experiment_is_in_the_default_reproduction():
    experiments = {run.experiment for run in RUNS}
    assert experiments == set(EXPERIMENTS) - {"demo"}
    assert {run.name for run in RUNS} >= {"transfer-paper-box", "transfer-wood-block",
                                          "push-center", "push-edge"}


def test_exploration_touch_claims_read_their_metrics():
    """The touch claims on metrics shaped like a run's (two concave peaks, two fingers):
    contact in every sample or not, elements changing at every peak or not."""
    (run,) = [r for r in RUNS if r.name == "exploration"]
    claims = {c.keys[0]: c for c in run.claims}
    kept = claims["share_in_contact_measured"]
    largest = claims["representative_element_changes_at_concave"]
    ring = claims["ring1_representative_element_changes_at_concave"]
    metrics = {"share_in_contact_measured": [1.0, 1.0],
               "representative_element_changes_at_concave": [[False, False]] * 2,
               "ring1_representative_element_changes_at_concave": [[True, True]] * 2,
               "contact_side_flips_at_concave": [[True, True], [True, True]]}
    assert [_verdict(c, metrics) for c in (kept, largest, ring)] == ["yes", "**no**", "yes"]
    metrics.update(share_in_contact_measured=[1.0, 0.999],
                   contact_side_flips_at_concave=[[True, True], [True, False]])
    assert [_verdict(c, metrics) for c in (kept, ring)] == ["**no**", "**no**"]
    metrics["ring1_representative_element_changes_at_concave"] = []  # no concave peak
    assert _verdict(ring, metrics) == "**no**"


def test_weight_change_creep_claim_reads_its_metric():
    (run,) = [r for r in RUNS if r.name == "weight-change"]
    (creep,) = [c for c in run.claims if c.keys == ("creep_over_45_s_at_heaviest_load_mm",)]
    verdicts = [_verdict(creep, {"creep_over_45_s_at_heaviest_load_mm": v})
                for v in (0.098, 0.1, 0.64, None)]
    assert verdicts == ["yes", "yes", "**no**", "**no**"]


def test_the_runs_that_take_the_most_plant_steps_are_the_weight_change_and_exploration():
    """What the parallel reproduce starts first: the weight change's 85 s on its 4 ms
    plant, then the exploration's 519 s at the station's 25 ms."""
    steps = {}
    for run in RUNS:
        experiment = get_experiment(run.experiment)
        scenario = load_scenario(overrides=run.overrides,
                                 defaults=experiment.default_scenario())
        steps[run.name] = plant_step_count(experiment, scenario)
    assert sorted(steps, key=lambda name: -steps[name])[:2] == ["weight-change",
                                                                "exploration"]
