"""The typed scenario: one dataclass tree of Drake's own config structs and ours, loaded
with `yaml_load_typed`, dumped with `yaml_dump_typed`, overridden from the command line
with `--set dotted.key=value`.

Every field is checked before anything is built, so bad input stops with one message
naming the field (as a dotted path) and what would be valid.
"""

import dataclasses as dc
import math
import typing
from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed
from pydrake.multibody.parsing import AddDirectives, ModelDirective
from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.analysis import SimulatorConfig

from tactile_drake.control.arm_trajectory import ArmTrajectoryConfig
from tactile_drake.experiments.exploration_config import ExplorationExperimentConfig
from tactile_drake.control.finger_controller import FingerControllerConfig
from tactile_drake.control.stiffness import StiffnessConfig
from tactile_drake.experiments.configs import (PushConfig, StiffnessExperimentConfig,
                                               WeightChangeConfig)
from tactile_drake.kinematics import UnreachableError, arm_ik
from tactile_drake.objects import OBJECTS
from tactile_drake.sensor.config import SensorConfig


class ScenarioError(ValueError):
    """A scenario field or file is invalid; the message names it and what is valid."""


@dc.dataclass
class FingertipConfig:
    """Contact properties of the compliant-hydroelastic fingertip domes (silicone rubber
    feelers over an acrylic dome). They replace the defaults written in the SDF."""
    hydroelastic_modulus: float = 1.0e6  # Pa
    hunt_crossley_dissipation: float = 5.0  # s/m
    friction: float = 0.8  # static = dynamic Coulomb coefficient
    resolution_hint: float = 0.005  # m, the dome's tetrahedral mesh


@dc.dataclass
class SceneConfig:
    """What stands in front of the arm (or under the press rig). Positions are in the arm
    frame AG, in millimetres; no controller reads any of these."""
    object: str = "paper_box"
    # (y_AG, z_AG) of the object's centre; it rests on the floor.
    object_position_mm: list[float] = dc.field(default_factory=lambda: [250.0, -200.0])
    object_yaw_deg: float = 0.0
    # Top of the place table above the floor; 0 means no table (release on the floor).
    place_surface_height_mm: float = 20.0
    # (y_AG, z_AG) of the place table's centre.
    place_table_position_mm: list[float] = dc.field(default_factory=lambda: [250.0, -100.0])
    # Press rig only: tilt of the pressed surface about the rig's y axis.
    press_tilt_deg: float = 0.0


@dc.dataclass
class MeshcatConfig:
    """Visualisation (off unless the CLI asks for it)."""
    show_contact_forces: bool = False


def _default_directives():
    return [ModelDirective(add_directives=AddDirectives(
        file="package://tactile_drake/scenes/arm_on_floor.dmd.yaml"))]


def _default_plant_config():
    # 10 ms: the scripted squeeze lifts the same 34-35 mm at 1, 5 and 10 ms, and only
    # 10 ms meets the real-time-factor target (scripts/benchmark.py, one core, 5 mm
    # dome mesh: RTF 12 at 10 ms, 6 at 5 ms, 1.3 at 1 ms).
    # Stiction tolerance 10 um/s: the lagged model's friction is regularised with
    # max(v_s, a solver term), and a held object creeps at about that speed times
    # r / sqrt(1 - r^2) (r = load / friction limit); with Drake's 0.1 mm/s the held cup
    # of the weight change crept 0.10-0.16 mm/s, with 10 um/s 0.01-0.03 mm/s.
    return MultibodyPlantConfig(time_step=0.01,
                                contact_model="hydroelastic_with_fallback",
                                discrete_contact_approximation="lagged",
                                stiction_tolerance=1.0e-5)


@dc.dataclass
class Scenario:
    random_seed: int = 0
    duration_s: float = 10.0
    simulator_config: SimulatorConfig = dc.field(default_factory=SimulatorConfig)
    plant_config: MultibodyPlantConfig = dc.field(default_factory=_default_plant_config)
    directives: list[ModelDirective] = dc.field(default_factory=_default_directives)
    scene: SceneConfig = dc.field(default_factory=SceneConfig)
    fingertip: FingertipConfig = dc.field(default_factory=FingertipConfig)
    meshcat: MeshcatConfig = dc.field(default_factory=MeshcatConfig)
    sensor: SensorConfig = dc.field(default_factory=SensorConfig)
    stiffness: StiffnessConfig = dc.field(default_factory=StiffnessConfig)
    finger_controller: FingerControllerConfig = dc.field(
        default_factory=FingerControllerConfig)
    arm_trajectory: ArmTrajectoryConfig = dc.field(default_factory=ArmTrajectoryConfig)
    stiffness_experiment: StiffnessExperimentConfig = dc.field(
        default_factory=StiffnessExperimentConfig)
    weight_change: WeightChangeConfig = dc.field(default_factory=WeightChangeConfig)
    push: PushConfig = dc.field(default_factory=PushConfig)
    exploration: ExplorationExperimentConfig = dc.field(
        default_factory=ExplorationExperimentConfig)


# ---------------------------------------------------------------------------------------
# Structure check: unknown keys and wrong kinds, with dotted names.

def _fields_of(schema):
    """(name, type) of a dataclass or a Drake config struct, or None for a leaf."""
    if dc.is_dataclass(schema):
        hints = typing.get_type_hints(schema)
        return [(f.name, hints[f.name]) for f in dc.fields(schema)]
    if hasattr(schema, "__fields__") and isinstance(schema.__fields__, tuple):
        return [(f.name, f.type) for f in schema.__fields__]
    return None


def _check_structure(data, schema, path):
    fields = _fields_of(schema)
    if fields is None or schema is ModelDirective:
        return  # leaves are type-checked by yaml_load_typed; directives by Drake
    where = path or "the scenario"
    if not isinstance(data, dict):
        raise ScenarioError(f"{where}: expected a mapping with keys "
                            f"{sorted(n for n, _ in fields)}, got {data!r}")
    known = dict(fields)
    for key, value in data.items():
        dotted = f"{path}.{key}" if path else str(key)
        if key not in known:
            raise ScenarioError(f"unknown scenario key '{dotted}'; valid keys of {where}: "
                                f"{', '.join(sorted(known))}")
        child = known[key]
        if typing.get_origin(child) is list:
            if not isinstance(value, list):
                raise ScenarioError(f"'{dotted}' must be a list, got {value!r}")
            (item,) = typing.get_args(child)
            for i, v in enumerate(value):
                _check_structure(v, item, f"{dotted}[{i}]")
        else:
            _check_structure(value, child, dotted)


def _load_into(text, defaults, source):
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise ScenarioError(f"{source}: not valid YAML: {e}") from None
    if data is None:
        return defaults
    _check_structure(data, Scenario, "")
    try:
        return yaml_load_typed(schema=Scenario, data=text, defaults=defaults)
    except (RuntimeError, ValueError, TypeError, AssertionError) as e:
        raise ScenarioError(f"{source}: {e}") from None


def parse_override(text):
    """'a.b.c=value' -> nested mapping {a: {b: {c: value}}} (value parsed as YAML)."""
    if "=" not in text:
        raise ScenarioError(f"--set expects dotted.key=value, got '{text}'")
    key, raw = text.split("=", 1)
    parts = key.strip().split(".")
    if not all(parts):
        raise ScenarioError(f"--set expects dotted.key=value, got '{text}'")
    try:
        value = yaml.safe_load(raw)
    except yaml.YAMLError as e:
        raise ScenarioError(f"--set {key}: value '{raw}' is not valid YAML: {e}") from None
    for part in reversed(parts):
        value = {part: value}
    return value


def load_scenario(path=None, overrides=(), defaults=None, check_calibration=True):
    """The scenario from `defaults` (or Scenario()), then the YAML file at `path`, then each
    `dotted.key=value` override; validated."""
    scenario = defaults if defaults is not None else Scenario()
    if path is not None:
        path = Path(path)
        if not path.is_file():
            raise ScenarioError(f"scenario file '{path}' does not exist")
        scenario = _load_into(path.read_text(), scenario, f"scenario file '{path}'")
    for text in overrides:
        scenario = _load_into(yaml.safe_dump(parse_override(text)), scenario,
                              f"--set {text}")
    validate(scenario, check_calibration)
    return scenario


def scenario_from_yaml(text):
    """A validated scenario from a YAML string (tests, notebooks)."""
    scenario = _load_into(text, Scenario(), "scenario text")
    validate(scenario)
    return scenario


def dump_scenario(scenario):
    return yaml_dump_typed(scenario)


# ---------------------------------------------------------------------------------------
# Value checks.

def _require(condition, field, message):
    if not condition:
        raise ScenarioError(f"'{field}' {message}")


def _positive(value, field):
    _require(isinstance(value, (int, float)) and math.isfinite(value) and value > 0,
             field, f"must be a positive number, got {value}")


def validate(scenario, check_calibration=True):
    """Raise ScenarioError naming the first invalid field."""
    _positive(scenario.plant_config.time_step, "plant_config.time_step")
    _positive(scenario.duration_s, "duration_s")
    valid_models = ("hydroelastic", "hydroelastic_with_fallback")
    _require(scenario.plant_config.contact_model in valid_models,
             "plant_config.contact_model",
             f"must be one of {valid_models} (the sensor reads hydroelastic pressure "
             f"fields), got '{scenario.plant_config.contact_model}'")
    # SAP-based approximations that run this arm's implicit joint PD stably at 10 ms;
    # 'tamsi' fails to converge and 'sap' goes NaN here.
    valid_approximations = ("lagged", "similar")
    _require(scenario.plant_config.discrete_contact_approximation in valid_approximations,
             "plant_config.discrete_contact_approximation",
             f"must be one of {valid_approximations}, got "
             f"'{scenario.plant_config.discrete_contact_approximation}'")
    ft = scenario.fingertip
    _positive(ft.hydroelastic_modulus, "fingertip.hydroelastic_modulus")
    _positive(ft.resolution_hint, "fingertip.resolution_hint")
    _require(ft.hunt_crossley_dissipation >= 0, "fingertip.hunt_crossley_dissipation",
             f"must be >= 0, got {ft.hunt_crossley_dissipation}")
    _require(ft.friction > 0, "fingertip.friction", f"must be > 0, got {ft.friction}")
    scene = scenario.scene
    _require(scene.object in OBJECTS or scene.object == "", "scene.object",
             f"must be one of {', '.join(sorted(OBJECTS))} (or '' for none), "
             f"got '{scene.object}'")
    for name in ("object_position_mm", "place_table_position_mm"):
        value = getattr(scene, name)
        _require(len(value) == 2, f"scene.{name}",
                 f"must be [y_AG, z_AG] in mm, got {value}")
    _require(0 <= scene.place_surface_height_mm <= 100, "scene.place_surface_height_mm",
             f"must be within [0, 100] mm, got {scene.place_surface_height_mm}")
    _require(-60 <= scene.press_tilt_deg <= 60, "scene.press_tilt_deg",
             f"must be within [-60, 60] degrees, got {scene.press_tilt_deg}")
    try:
        scenario.sensor.validate(check_calibration)
    except (ValueError, FileNotFoundError) as e:
        raise ScenarioError(f"'sensor': {e}") from None
    for name in ("stiffness", "finger_controller", "arm_trajectory", "exploration",
                 "stiffness_experiment", "weight_change", "push"):
        try:
            getattr(scenario, name).validate()
        except ValueError as e:
            raise ScenarioError(f"'{name}': {e}") from None
    for name in ("p_AG_initial", "p_AG_A", "p_AG_grasp", "p_AG_B", "p_AG_C"):
        try:
            arm_ik(getattr(scenario.arm_trajectory, name), what=f"'arm_trajectory.{name}'")
        except UnreachableError as e:
            raise ScenarioError(str(e)) from None
