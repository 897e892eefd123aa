from tactile_drake.registry import EXPERIMENTS
from tactile_drake.reproduce import RUNS, Claim, Run, reproduce


def test_reproduce_writes_a_report_with_every_run_and_claim(tmp_path):
    runs = [Run("demo-wood", "demo", ("scene.object=wood_block", "duration_s=4.0"),
                "station smoke test",
                (Claim("the object is lifted", ("object_lift_mm",),
                       lambda m: m["object_lift_mm"] > 5),
                 Claim("an impossible claim", ("object_lift_mm",),
                       lambda m: m["object_lift_mm"] > 1e6)))]
    results = reproduce(tmp_path, progress=False, runs=runs)
    report = (tmp_path / "report.md").read_text()
    assert "| demo-wood | station smoke test | the object is lifted |" in report
    assert "| yes |" in report and "| **no** |" in report
    assert "![squeeze_demo](demo-wood/figures/squeeze_demo.png)" in report
    assert results["demo-wood"]["object_lift_mm"] > 5


def test_every_paper_experiment_is_in_the_default_reproduction():
    experiments = {run.experiment for run in RUNS}
    assert experiments == set(EXPERIMENTS) - {"demo"}
    assert {run.name for run in RUNS} >= {"transfer-paper-box", "transfer-wood-block",
                                          "push-center", "push-edge"}
