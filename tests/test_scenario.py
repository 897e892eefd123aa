import re

import pytest
import yaml

from tactile_drake.errors import ScenarioError
from tactile_drake.experiments.field_ranges import TABLE, field_ranges, leaf_fields
from tactile_drake.experiments.scenario import (Scenario, dump_scenario, load_scenario,
                                                parse_override, scenario_from_yaml)
from tactile_drake.ranges import ListOf, MappingOf, Range
from tactile_drake.station.config import StationConfig

from range_messages import RANGE_WORDS


def test_yaml_round_trip(tmp_path):
    scenario = load_scenario(overrides=["scene.object=wood_block",
                                        "plant_config.time_step=0.01",
                                        "scene.object_position_mm=[250, -190]"])
    path = tmp_path / "s.yaml"
    path.write_text(dump_scenario(scenario))
    again = load_scenario(path)
    assert dump_scenario(again) == dump_scenario(scenario)
    assert again.scene.object == "wood_block"
    assert again.plant_config.time_step == 0.01
    assert again.scene.object_position_mm == [250.0, -190.0]
    # Fields not overridden keep their defaults (nested merge).
    assert again.fingertip.hydroelastic_modulus == Scenario().fingertip.hydroelastic_modulus


def test_override_parsing():
    assert parse_override("a.b=1.5") == {"a": {"b": 1.5}}
    assert parse_override("a=[1, 2]") == {"a": [1, 2]}
    with pytest.raises(ScenarioError, match="dotted.key=value"):
        parse_override("novalue")


@pytest.mark.parametrize("text, message", [
    ("scene: {objekt: paper_box}", r"unknown scenario key 'scene.objekt'.*object"),
    ("scenery: {}", r"unknown scenario key 'scenery'"),
    ("plant_config: {time_stepp: 0.01}", r"'plant_config.time_stepp'.*time_step"),
    ("fingertip: {friction: slippery}", r"could not convert|friction"),
    ("random_seed: 1.5", r"random_seed"),
    ("plant_config: {time_step: 0.0}", r"'plant_config.time_step' must be a number within \(0, "),
    ("plant_config: {time_step: -0.001}", r"'plant_config.time_step' must be a number within"),
    ("scene: {object: rubber_duck}", r"'scene.object' must be a catalogue name .*paper_box"),
    ("scene: {object_position_mm: [1, 2, 3]}", r"scene.object_position_mm"),
    ("scene: [1, 2]", r"scene: expected a mapping"),
    ("scene: {object: [paper_box", r"not valid YAML"),
    ("plant_config: {discrete_contact_approximation: sap}",
     r"'plant_config.discrete_contact_approximation' must be one of"),
    ("arm_trajectory: {p_AG_C: [0.6, 0.25, -0.1]}", r"'arm_trajectory.p_AG_C'.*out of the"),
    ("finger_controller: {soft_target_force: 2.0}", r"exceeds max_force F2"),
    ("stiffness: {soft_below: -1}", r"'stiffness.soft_below'"),
])
def test_bad_input_names_the_field(text, message):
    with pytest.raises(ScenarioError, match=message):
        scenario_from_yaml(text)


def test_missing_scenario_file(tmp_path):
    with pytest.raises(ScenarioError, match="does not exist"):
        load_scenario(tmp_path / "nope.yaml")


def test_the_yaml_layout_keeps_the_station_fields_at_the_top_level():
    data = yaml.safe_load(dump_scenario(Scenario()))
    assert list(data) == [
        "random_seed", "duration_s", "simulator_config", "plant_config", "directives",
        "scene", "fingertip", "meshcat", "sensor", "stiffness", "finger_controller",
        "arm_trajectory", "stiffness_experiment", "weight_change", "push", "exploration"]
    scenario = load_scenario(overrides=["scene.object=wood_block",
                                        "fingertip.friction=0.6"])
    station = scenario.station_config()
    assert isinstance(station, StationConfig)
    assert station.scene is scenario.scene and station.fingertip.friction == 0.6
    assert station.plant_config is scenario.plant_config


def test_set_changes_one_element_of_a_list_field():
    from tactile_drake.experiments.scenario import load_scenario
    scenario = load_scenario(None, ["scene.object_position_mm[1]=-190.5",
                                    "weight_change.pours[1][1]=33"])
    assert scenario.scene.object_position_mm == [250.0, -190.5]
    assert scenario.weight_change.pours[1] == [55.0, 33.0]
    for bad, message in (("scene.object_position_mm[2]=1", r"object_position_mm\[2\]' is not"),
                         ("scene.nokey[0]=1", "unknown scenario key 'scene.nokey'"),
                         ("scene.object_yaw_deg[0]=1", "is not an element of a list")):
        with pytest.raises(ScenarioError, match=message):
            load_scenario(None, [bad])


# Each field's range is declared once: the walk's check and message come from it, and no
# other place states a range (at most a rule joining fields refuses a value within it).
RANGES = field_ranges(Scenario)
NUMERIC = sorted(path for path, spec in RANGES.items() if isinstance(spec, Range))


def _inside(spec):
    """Values within the range: its ends, or just inside an open one."""
    step = 1 if spec.integer else 1e-9 * max(1.0, abs(spec.high - spec.low))
    return [spec.low + step if spec.low_open else spec.low,
            spec.high - step if spec.high_open else spec.high]


@pytest.mark.parametrize("path", NUMERIC)
def test_a_numeric_field_is_refused_by_its_range_alone(path):
    spec = RANGES[path]
    for value in _inside(spec):
        try:
            load_scenario(overrides=[f"{path}={value!r}"])
        except ScenarioError as e:
            assert not RANGE_WORDS.search(str(e)), f"{path}={value!r} is in its range: {e}"
    outside = spec.low if spec.low_open else spec.low - (1 if spec.integer else 1e-3)
    with pytest.raises(ScenarioError, match=re.escape(
            f"'{path}' must be {spec.describe()}, got ")):
        load_scenario(overrides=[f"{path}={outside!r}"])


def test_each_field_has_one_range_and_the_table_only_what_cannot_declare_its_own():
    declared = [path for path, _, spec in leaf_fields(Scenario) if spec is not None]
    assert not set(declared) & set(TABLE)
    assert set(TABLE) <= set(RANGES)  # no entry for a field the scenario lacks
    assert all(path.split(".")[0] in ("simulator_config", "plant_config", "scene",
                                      "fingertip", "meshcat", "sensor") for path in TABLE)


def test_hold_repush_distance_0_is_refused_by_its_range():
    with pytest.raises(ScenarioError, match=re.escape(
            "'finger_controller.hold_repush_distance' must be a number within (0, 0.01] m, "
            "got 0")):
        load_scenario(overrides=["finger_controller.hold_repush_distance=0"])


SUFFIX_UNITS = {"_mm": "mm", "_deg": "deg", "_ml": "ml", "_px": "px", "_s": "s", "_m": "m",
                "_N": "N"}


def _named_ranges():
    """(dotted name, Range) of each numeric field, list item and optics key."""
    for path, spec in RANGES.items():
        if isinstance(spec, MappingOf):
            yield from ((f"{path}.{key}", item) for key, item in spec.items.items())
        elif isinstance(spec, ListOf) and isinstance(spec.item, Range):
            yield path, spec.item
        elif isinstance(spec, Range):
            yield path, spec


def test_a_unit_suffix_names_the_fields_unit_and_a_non_si_unit_has_one():
    for name, spec in _named_ranges():
        suffix = "_" + name.rsplit(".", 1)[-1].rsplit("_", 1)[-1]
        if suffix in SUFFIX_UNITS:
            assert spec.unit == SUFFIX_UNITS[suffix], name
        elif spec.unit in ("mm", "deg", "ml", "px"):
            raise AssertionError(f"{name} is in {spec.unit} without saying so")


def test_the_paper_preset_sets_the_papers_rules_and_carry_where_it_stands():
    from tactile_drake.control.arm_trajectory import PAPER_CARRY
    from tactile_drake.control.finger_controller import PAPER_RULES
    paper = load_scenario(None, ["finger_controller.grip=fixed", "preset=paper"])
    for key, value in PAPER_RULES.items():
        assert getattr(paper.finger_controller, key) == value, key
    for key, value in PAPER_CARRY.items():
        assert getattr(paper.arm_trajectory, key) == value, key
    # Later overrides win over the preset's.
    fixed = load_scenario(None, ["preset=paper", "finger_controller.grip=fixed"])
    assert fixed.finger_controller.grip == "fixed"
    with pytest.raises(ScenarioError, match=r"preset=papers: no preset 'papers'; the "
                                            r"presets are 'paper'"):
        load_scenario(None, ["preset=papers"])
