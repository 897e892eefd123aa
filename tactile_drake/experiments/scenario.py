"""The typed scenario: one dataclass tree of Drake's own config structs and ours, loaded
with `yaml_load_typed`, dumped with `yaml_dump_typed`, overridden from the command line
with `--set dotted.key=value`. It composes the station's fields (`station_config()`
gives the StationConfig), the sensor, the controllers and the experiment configs, at the
top level of the YAML.

Every field is checked before anything is built, so bad input stops with one message
naming the field (as a dotted path) and what would be valid; each field's range is
declared once, beside its default (tactile_drake/ranges.py).

Units: a field is in SI (m, s, N, kg, rad, Pa) without a suffix; a field in another unit
names it as a suffix (`_mm`, `_deg`, `_ml`, `_px`), e.g. the scene's positions in mm,
`object_yaw_deg`. An SI suffix may stay where it reads better (`duration_s`,
`magnitude_N`, `footprint_diameter_m`); it then names that SI unit, never another.
"""

import copy
import dataclasses as dc
import itertools
import json
import math
import re
import typing
from pathlib import Path

import numpy as np
import yaml
from pydrake.math import RotationMatrix
from pydrake.common.yaml import yaml_dump_typed
from pydrake.multibody.parsing import ModelDirective
from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.analysis import SimulatorConfig

from tactile_drake.control.arm_trajectory import PAPER_CARRY, ArmTrajectoryConfig
from tactile_drake.experiments.exploration_config import ExplorationExperimentConfig
from tactile_drake.control.finger_controller import PAPER_RULES, FingerControllerConfig
from tactile_drake.control.stiffness import StiffnessConfig
from tactile_drake.errors import ScenarioError
from tactile_drake.experiments.field_ranges import fields_of, check_field_ranges
from tactile_drake.experiments.configs import (PushConfig, StiffnessExperimentConfig,
                                               WeightChangeConfig)
from tactile_drake.arm import geometry as geo
from tactile_drake.arm.kinematics import UnreachableError, arm_ik
from tactile_drake.ranges import positive, ranged
from tactile_drake.sensor.config import SensorConfig
from tactile_drake.typed_yaml import load_typed, one_line
from tactile_drake.station.config import (ARM_SCENE, FingertipConfig, MeshcatConfig,
                                          SceneConfig, StationConfig, default_plant_config,
                                          scene_directives)
from tactile_drake.station.objects import object_kind, object_spec, resolve_path

GRASP_POINT_AG = (0.220, 0.250, -0.200)  # m, seed 000 Table 1's grasping point
_STATION_FIELDS = tuple(f.name for f in dc.fields(StationConfig))


@dc.dataclass
class Scenario:
    """One run's whole input: the station, the sensor, the controllers and the
    experiments' own settings."""
    random_seed: int = ranged(0, 0, 2**32 - 1, integer=True)
    duration_s: float = positive(10.0, 3600, "s")
    simulator_config: SimulatorConfig = dc.field(default_factory=SimulatorConfig)
    # The station's fields (StationConfig), at the top level as in every scenario file.
    plant_config: MultibodyPlantConfig = dc.field(default_factory=default_plant_config)
    directives: list[ModelDirective] = dc.field(
        default_factory=lambda: scene_directives(ARM_SCENE))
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

    def station_config(self):
        """The StationConfig of this scenario (the same objects, not copies)."""
        return StationConfig(**{name: getattr(self, name) for name in _STATION_FIELDS})


def carry_trajectory(lift_m=0.030, grasp_point_AG=GRASP_POINT_AG):
    """Arm waypoints of the grasp-and-hold experiments: the hand starts at the grasping
    point with the fingers open around the object (initial = A = grasping point, so
    MOVE1-2 are empty, as on seed 001's test jig), grasps there, lifts by `lift_m`
    (MOVE4, fast speed, to B) and carries the object at B (release=False), no higher
    (carry_lift 0: nothing to carry over)."""
    grasp = list(grasp_point_AG)
    lifted = [grasp[0] - lift_m, grasp[1], grasp[2]]  # up is -x_AG
    return ArmTrajectoryConfig(p_AG_initial=grasp, p_AG_A=grasp, p_AG_grasp=grasp,
                               p_AG_B=lifted, release=False, carry_lift=0.0)


def carry_scenario(grasp_point_AG=GRASP_POINT_AG, **scenario_fields):
    """A Scenario for the grasp-and-hold experiments: carry_trajectory() and the fingers
    starting 5 mm from a 40 mm object's faces (the test jig of seed 001 Fig. 5 starts
    next to the object; the transfer opens wider, for an object off its nominal place)."""
    return Scenario(arm_trajectory=carry_trajectory(grasp_point_AG=grasp_point_AG),
                    finger_controller=FingerControllerConfig(
                        initial_fingertip_x_FG=[0.035, -0.035]),
                    **scenario_fields)


# ---------------------------------------------------------------------------------------
# Structure check: unknown keys and wrong kinds, with dotted names.

def _check_structure(data, schema, path):
    fields = fields_of(schema)
    if fields is None or schema is ModelDirective:
        return  # leaves are type-checked by yaml_load_typed; directives by Drake
    where = path or "the scenario"
    if not isinstance(data, dict):
        raise ScenarioError(f"{where}: expected a mapping with keys "
                            f"{sorted(n for n, _, _ in fields)}, got {data!r}")
    known = {name: child for name, child, _ in fields}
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
    return load_typed(text, Scenario, defaults, source,
                      lambda data: _check_structure(data, Scenario, ""), ScenarioError)


def parse_override(text):
    """'a.b.c=value' -> nested mapping {a: {b: {c: value}}} (value parsed as YAML)."""
    if "=" not in text:
        raise ScenarioError(f"--set expects dotted.key=value, got '{text}'")
    key, raw = text.split("=", 1)
    parts = key.strip().split(".")
    if not all(parts):
        raise ScenarioError(f"--set expects dotted.key=value, got '{text}'")
    try:
        # Nothing after '=' is the empty string (a shell turns key='' into key=).
        value = yaml.safe_load(raw) if raw.strip() else ""
    except yaml.YAMLError as e:
        raise ScenarioError(f"--set {key}: value '{raw}' is not valid YAML: "
                            f"{one_line(e)}") from None
    for part in reversed(parts):
        value = {part: value}
    return value


_INDEXED_KEY = re.compile(r"^(?P<key>[^\[\]=]+)(?P<indices>(\[\d+\])+)$")


def expand_indexed(text, scenario):
    """'a.b[1]=v' (or 'a.b[0][1]=v') -> 'a.b=[...]': the whole list as it stands in
    `scenario` with that one element replaced, so --set can change one element of a
    list field. Other overrides pass through unchanged."""
    key, sep, raw = text.partition("=")
    match = _INDEXED_KEY.match(key.strip())
    if not sep or not match:
        return text
    dotted = match["key"]
    indices = [int(i) for i in re.findall(r"\[(\d+)\]", match["indices"])]
    value = scenario
    for part in dotted.split("."):
        if not hasattr(value, part):
            raise ScenarioError(f"--set {text}: unknown scenario key '{dotted}'")
        value = getattr(value, part)
    whole = copy.deepcopy(value)
    target = whole
    for depth, i in enumerate(indices):
        if not isinstance(target, list) or not 0 <= i < len(target):
            where = dotted + "".join(f"[{j}]" for j in indices[:depth + 1])
            raise ScenarioError(f"--set {text}: '{where}' is not an element of a list "
                                f"(the value there is {target!r})")
        if depth < len(indices) - 1:
            target = target[i]
    try:
        target[indices[-1]] = yaml.safe_load(raw)
    except yaml.YAMLError as e:
        raise ScenarioError(f"--set {key}: value '{raw}' is not valid YAML: {e}") from None
    return f"{dotted}={json.dumps(whole)}"


# Named sets of overrides: `--set preset=NAME` applies them where it stands.
PRESETS = {"paper": tuple(
    [f"finger_controller.{key}={json.dumps(value)}" for key, value in PAPER_RULES.items()]
    + [f"arm_trajectory.{key}={json.dumps(value)}" for key, value in PAPER_CARRY.items()])}


def expand_presets(overrides):
    """The overrides with each `preset=NAME` replaced by PRESETS[NAME], in place."""
    expanded = []
    for text in overrides:
        key, _, name = text.partition("=")
        if key.strip() != "preset":
            expanded.append(text)
        elif name.strip() in PRESETS:
            expanded.extend(PRESETS[name.strip()])
        else:
            raise ScenarioError(f"--set {text}: no preset {name.strip()!r}; the presets "
                                f"are {', '.join(map(repr, PRESETS))}")
    return expanded


def load_scenario(path=None, overrides=(), defaults=None, check_calibration=True):
    """The scenario from `defaults` (or Scenario()), then the YAML file at `path`, then each
    `dotted.key=value` override (`key[i]=value` sets one element of a list; `preset=NAME`
    sets PRESETS[NAME]); validated."""
    scenario = defaults if defaults is not None else Scenario()
    if path is not None:
        path = Path(path)
        if path.is_dir():
            raise ScenarioError(f"scenario file '{path}' is a directory, not a YAML file")
        if not path.is_file():
            raise ScenarioError(f"scenario file '{path}' does not exist")
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError as e:
            raise ScenarioError(f"scenario file '{path}' is not UTF-8 text (byte "
                                f"{e.start}); is it a YAML file?") from None
        except OSError as e:
            raise ScenarioError(f"scenario file '{path}' cannot be read: "
                                f"{e.strerror}") from None
        scenario = _load_into(text, scenario, f"scenario file '{path}'")
    for text in expand_presets(overrides):
        scenario = _load_into(yaml.safe_dump(parse_override(expand_indexed(text, scenario))),
                              scenario, f"--set {text}")
    _resolve_object_path(scenario)
    validate(scenario, check_calibration)
    return scenario


def scenario_from_yaml(text):
    """A validated scenario from a YAML string (tests, notebooks)."""
    scenario = _load_into(text, Scenario(), "scenario text")
    _resolve_object_path(scenario)
    validate(scenario)
    return scenario


def _resolve_object_path(scenario):
    """An object file named relative to the current directory, made absolute: the run
    directory's scenario.yaml then names the same file from anywhere."""
    if isinstance(scenario.scene.object, str):
        scenario.scene.object = resolve_path(scenario.scene.object)


def dump_scenario(scenario):
    return yaml_dump_typed(scenario)


# ---------------------------------------------------------------------------------------
# Value checks.

def validate(scenario, check_calibration=True):
    """Raise ScenarioError naming the first invalid field."""
    check_field_ranges(scenario)
    scenario.station_config().validate()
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


def graspable_object_spec(scenario, experiment):
    """The ObjectSpec of the scene's object; ScenarioError unless it is named by
    scene.object (models added by the directives are scenery) and free."""
    scene = scenario.scene
    if object_kind(scene.object) == "none":
        raise ScenarioError(
            f"'scene.object' must name the object the fingers grasp in the {experiment} "
            "(a catalogue name, box or cylinder, an .sdf or .urdf file, or a package:// "
            "URL), got '' (models the directives add are scenery to the station)")
    spec = object_spec(scene)
    if spec.welded:
        raise ScenarioError(f"'scene.object' must be an object the fingers can lift in "
                            f"the {experiment}; '{scene.object}' is welded to the world")
    return spec


def check_grasped_object(scenario, experiment):
    """Raise ScenarioError unless the scene holds an object the fingers can grasp for
    `experiment` (graspable_object_spec) narrow enough across the closing direction
    (y_AG), at its yaw and offset from the grasping point, for the open fingers to
    stand clear of it."""
    scene = scenario.scene
    spec = graspable_object_spec(scenario, experiment)
    offset = scene.object_position_mm[0] * 1e-3 - scenario.arm_trajectory.p_AG_grasp[1]
    # The bounding box's corners' y_AG about O (the torso stands world-aligned, as in
    # the arm's scene; the object turns by its yaw about z_W).
    yaw = math.radians(scene.object_yaw_deg)
    R_AG_O = geo.R_TORSO_AG.T @ RotationMatrix.MakeZRotation(yaw).matrix()
    corners = np.array(list(itertools.product(*zip(spec.p_O_min, spec.p_O_max))))
    corners_y = corners @ R_AG_O[1]
    near1, near2 = offset + corners_y.max(), offset + corners_y.min()  # fingers 1, 2
    x1, x2 = scenario.finger_controller.initial_fingertip_x_FG
    face1, face2 = x1 - geo.DOME_RADIUS, x2 + geo.DOME_RADIUS
    # Touching an open dome is clear enough (the closing fingers push it between them);
    # the tolerance keeps the round-off of an object face exactly there on this side.
    touch = 1e-9  # m
    if not (near1 <= face1 + touch and near2 >= face2 - touch):
        field = ("scene.object_width_mm" if object_kind(scene.object) == "parametric"
                 else "scene.object")
        raise ScenarioError(
            f"'{field}': the object spans {near2 * 1e3:+.1f} to {near1 * 1e3:+.1f} mm "
            f"along the closing direction y_AG about the grasping point (yaw "
            f"{scene.object_yaw_deg:g} deg, centre {offset * 1e3:+.1f} mm off it); the "
            f"open fingers' domes (finger_controller.initial_fingertip_x_FG) stand at "
            f"{face2 * 1e3:+.1f} to {face1 * 1e3:+.1f} mm: open them wider or place it "
            "nearer")
