"""Sweep specs: typed loading, refusal before any trial, deterministic draws."""

import re

import pytest

from tactile_drake.sweep import experiments_api as api
from tactile_drake.sweep.spec import (SPECS_DIR, SweepSpecError, check_spec, draw_trial,
                                      load_spec, spec_inputs, trial_overrides)


def write(tmp_path, text, name="spec.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return path


SPEC = """
experiment: transfer
trials: 4
seed: 7
parameters:
  scene.object: !Choice {values: [paper_box, wood_block]}
  scene.object_yaw_deg: !Uniform {min: -15, max: 15}
  fingertip.friction: !Normal {mean: 0.8, std: 0.1, min: 0.5, max: 1.0}
  fingertip.hydroelastic_modulus: !LogUniform {min: 5.0e5, max: 2.0e6}
  random_seed: !IntegerRange {min: 0, max: 9}
variants:
  paper: []
  slippery: ["fingertip.friction=0.5"]
"""


def check(spec):
    check_spec(spec, lambda: api.default_scenario(spec.experiment), api.load_scenario)


def test_a_spec_loads_typed_and_draws_in_range(tmp_path):
    spec = load_spec(write(tmp_path, SPEC))
    assert spec.trials == 4 and spec.variant_names() == ["paper", "slippery"]
    for i in range(spec.trials):
        d = draw_trial(spec, i)
        assert d["scene.object"] in ("paper_box", "wood_block")
        assert -15 <= d["scene.object_yaw_deg"] <= 15
        assert 0.5 <= d["fingertip.friction"] <= 1.0
        assert 5.0e5 <= d["fingertip.hydroelastic_modulus"] <= 2.0e6
        assert isinstance(d["random_seed"], int) and 0 <= d["random_seed"] <= 9
    check(spec)


def test_draws_are_a_function_of_seed_and_index_only(tmp_path):
    spec = load_spec(write(tmp_path, SPEC))
    assert draw_trial(spec, 2) == draw_trial(load_spec(write(tmp_path, SPEC, "b.yaml")), 2)
    assert draw_trial(spec, 2) != draw_trial(spec, 3)
    reordered = SPEC.replace("  random_seed: !IntegerRange {min: 0, max: 9}\n", "")
    reordered = reordered.replace("parameters:\n",
                                  "parameters:\n  random_seed: !IntegerRange {min: 0, max: 9}\n")
    assert draw_trial(load_spec(write(tmp_path, reordered, "c.yaml")), 1) == \
        draw_trial(spec, 1)


def test_variants_share_the_draws_and_add_their_overrides(tmp_path):
    spec = load_spec(write(tmp_path, SPEC))
    paper, slippery = (trial_overrides(spec, 1, v) for v in ("paper", "slippery"))
    assert slippery[:-1] == paper and slippery[-1] == "fingertip.friction=0.5"


def test_set_overrides_the_spec_and_changes_its_inputs(tmp_path):
    path = write(tmp_path, SPEC)
    spec = load_spec(path, ["trials=9", "parameters.scene.object_yaw_deg.max=5"])
    assert spec.trials == 9 and spec.parameters["scene.object_yaw_deg"].max == 5
    assert spec_inputs(spec)["spec"] != spec_inputs(load_spec(path))["spec"]


@pytest.mark.parametrize("text,message", [
    ("trials: 0\nvariants: {a: []}\n", "'trials' must be an integer >= 1"),
    ("trails: 3\n", "unknown sweep spec key 'trails'"),
    ("trials: 3\ntrials: 4\nvariants: {a: []}\n", "duplicate key 'trials' (line 2"),
    ("trials: 3\n", "'variants' must name at least one"),
    ("trial_timeout_s: .nan\n", "'trial_timeout_s'"),
    ("parameters:\n  fingertip.friction: !Normal {mean: 0.8, std: 0.1}\n",
     "'parameters.fingertip.friction': !Normal needs finite min and max"),
    ("parameters:\n  fingertip.friction: !Uniform {min: 1.0, max: 0.5}\n",
     "needs finite min <= max"),
    ("parameters:\n  fingertip.friction: !LogUniform {min: 0, max: 1}\n", "min > 0"),
    ("parameters:\n  fingertip.friction: !Gamma {k: 1}\n", "!Uniform"),
    ("parameters:\n  scene.object: !Choice {values: []}\n", "at least one value"),
])
def test_a_bad_spec_is_refused_naming_the_field(tmp_path, text, message):
    if "variants" not in text and "trials: 3" not in text:
        text += "variants: {default: []}\n"
    with pytest.raises(SweepSpecError, match=re.escape(message)):
        load_spec(write(tmp_path, text))


def test_set_on_a_parameter_keeps_its_distribution(tmp_path):
    spec = load_spec(write(tmp_path, SPEC), ["parameters.fingertip.friction.std=0.2"])
    assert spec.parameters["fingertip.friction"].std == 0.2
    assert type(spec.parameters["fingertip.friction"]).__name__ == "Normal"
    with pytest.raises(SweepSpecError, match="has fields mean, std, min, max"):
        load_spec(write(tmp_path, SPEC), ["parameters.fingertip.friction.sd=0.2"])


@pytest.mark.parametrize("parameter,message", [
    ("scene.place_surface_height_mm: !Uniform {min: 0, max: 500}",
     "'parameters.scene.place_surface_height_mm' can draw 500.0"),
    ("scene.no_such_key: !Uniform {min: 0, max: 1}", "no_such_key"),
    ("scene.object: !Choice {values: [paper_box, anvil]}", "can draw 'anvil'"),
])
def test_a_draw_the_scenario_refuses_is_caught_before_any_trial(tmp_path, parameter,
                                                                message):
    spec = load_spec(write(tmp_path, f"variants: {{default: []}}\nparameters:\n  {parameter}\n"))
    with pytest.raises(SweepSpecError, match=message):
        check(spec)


GRIDS = """
  scene.object: !Grid {values: [paper_box, wood_block], every: 3}
  scene.object_position_mm[1]: !Grid {values: ["-205", "-200", "-195"]}
"""


def test_a_grid_enumerates_its_values_by_trial_index(tmp_path):
    spec = load_spec(write(tmp_path, "variants: {default: []}\nparameters:" + GRIDS))
    assert [draw_trial(spec, i)["scene.object_position_mm[1]"] for i in range(7)] == \
        [-205, -200, -195, -205, -200, -195, -205]
    assert [draw_trial(spec, i)["scene.object"] for i in range(7)] == \
        ["paper_box"] * 3 + ["wood_block"] * 3 + ["paper_box"]
    check(spec)


def test_two_grids_with_every_1_and_every_len_enumerate_their_product(tmp_path):
    spec = load_spec(write(tmp_path, "variants: {default: []}\nparameters:" + GRIDS))
    pairs = [(d["scene.object"], d["scene.object_position_mm[1]"])
             for d in (draw_trial(spec, i) for i in range(6))]
    assert sorted(pairs) == sorted((o, z) for o in ("paper_box", "wood_block")
                                   for z in (-205, -200, -195))


def test_a_grid_leaves_the_other_draws_as_they_were(tmp_path):
    # The grid keys sort among the random ones: were a grid to take a random number,
    # scene.object_yaw_deg (after them) would draw another value.
    plain = load_spec(write(tmp_path, SPEC.replace("  scene.object: !Choice {values: "
                                                    "[paper_box, wood_block]}\n", "")))
    gridded = load_spec(write(tmp_path, SPEC.replace(
        "  scene.object: !Choice {values: [paper_box, wood_block]}\n", GRIDS.lstrip("\n")),
        "b.yaml"))
    for i in range(5):
        d = draw_trial(gridded, i)
        del d["scene.object"], d["scene.object_position_mm[1]"]
        assert d == draw_trial(plain, i)


@pytest.mark.parametrize("grid,message", [
    ("!Grid {values: []}", "'parameters.scene.object': !Grid needs at least one value"),
    ("!Grid {every: 2}", "'parameters.scene.object': !Grid needs at least one value"),
    ("!Grid {values: [paper_box], every: 0}",
     "'parameters.scene.object.every': !Grid needs an integer >= 1, got 0"),
    ("!Grid {values: [paper_box], every: 1.5}",
     "'parameters.scene.object.every' must be an integer, got 1.5"),
    ("!Grid {values: [paper_box, -200]}",
     "'parameters.scene.object.values[1]' is -200; write each value as quoted YAML text"),
])
def test_a_bad_grid_is_refused_naming_the_field(tmp_path, grid, message):
    with pytest.raises(SweepSpecError, match=re.escape(message)):
        load_spec(write(tmp_path, f"variants: {{default: []}}\nparameters:\n"
                                  f"  scene.object: {grid}\n"))


def test_set_on_a_grid_refuses_a_fractional_every(tmp_path):
    path = write(tmp_path, "variants: {default: []}\nparameters:" + GRIDS)
    assert load_spec(path, ["parameters.scene.object.every=2"]).parameters[
        "scene.object"].every == 2
    with pytest.raises(SweepSpecError, match="'parameters.scene.object.every' must be an "
                                             "integer, got 1.5"):
        load_spec(path, ["parameters.scene.object.every=1.5"])


def test_a_grid_value_the_scenario_refuses_is_caught_before_any_trial(tmp_path):
    spec = load_spec(write(tmp_path, "variants: {default: []}\nparameters:\n"
                                     "  scene.object: !Grid {values: [paper_box, anvil]}\n"))
    with pytest.raises(SweepSpecError, match="can draw 'anvil'"):
        check(spec)


def test_a_bad_variant_is_refused_naming_it(tmp_path):
    spec = load_spec(write(tmp_path, "variants:\n  broken: ['fingertip.friction=-1']\n"))
    with pytest.raises(SweepSpecError, match="variant 'broken'.*fingertip.friction"):
        check(spec)


def test_shipped_specs_load_and_check():
    names = sorted(path.stem for path in SPECS_DIR.glob("*.yaml"))
    assert {"robust-transfer", "object-generalization", "catalogue-transfer"} <= set(names)
    for name in names:
        check(load_spec(name))
