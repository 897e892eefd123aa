"""The valid range of every value field of the scenario, ours and Drake's config structs
alike, in one table keyed by the field's dotted path, and one generic walk that checks a
Scenario against it before anything is built.

Each range is finite and physically sensible for this arm, its sensor and its objects:
wide enough for every experiment's default and for reasonable studies, narrow enough that
a value inside it neither crashes Drake nor runs nonsense (a sensor period of inf, a
friction of 1e300). Cross-field rules (soft_below <= hard_above, the layout's ring
counts matching its angles, reachability) stay with each config's `validate()`.

A numeric field without an entry is still refused when not finite, and
`missing_entries(Scenario)` lists it so the coverage test names it.
"""

import dataclasses as dc
import math
import typing

from pydrake.multibody.parsing import ModelDirective
from pydrake.systems.analysis import GetIntegrationSchemes

from tactile_drake.control import finger_rules
from tactile_drake.errors import ScenarioError
from tactile_drake.station.objects import OBJECTS


@dc.dataclass(frozen=True)
class Range:
    """A number within [low, high] (an end is excluded when its *_open flag is set)."""
    low: float
    high: float
    unit: str = ""
    low_open: bool = False
    high_open: bool = False
    integer: bool = False

    def describe(self):
        unit = f" {self.unit}" if self.unit else ""
        kind, fmt = ("an integer", "d") if self.integer else ("a number", "g")
        return (f"{kind} within {'(' if self.low_open else '['}{self.low:{fmt}}, "
                f"{self.high:{fmt}}{')' if self.high_open else ']'}{unit}")

    def problem(self, value):
        """None if `value` is valid, else what is wrong with it."""
        numeric = (int,) if self.integer else (int, float)
        if isinstance(value, bool) or not isinstance(value, numeric):
            return f"must be {self.describe()}, got {value!r}"
        above = value > self.low if self.low_open else value >= self.low
        below = value < self.high if self.high_open else value <= self.high
        if not (math.isfinite(value) and above and below):
            return f"must be {self.describe()}, got {value!r}"
        return None


@dc.dataclass(frozen=True)
class Choice:
    """One of a fixed set of values (strings, or a single fixed number)."""
    values: tuple
    why: str = ""

    def describe(self):
        return "one of " + ", ".join(repr(v) for v in self.values) + (
            f" ({self.why})" if self.why else "")

    def problem(self, value):
        if value in self.values and type(value) in {type(v) for v in self.values}:
            return None
        return f"must be {self.describe()}, got {value!r}"


@dc.dataclass(frozen=True)
class Text:
    """Any string (e.g. a file name, checked where it is opened)."""

    def problem(self, value):
        return None if isinstance(value, str) else f"must be a string, got {value!r}"


@dc.dataclass(frozen=True)
class ListOf:
    """A list of min_len..max_len items, each valid for `item`; `names` says what each
    position means in the message (e.g. '[y_AG, z_AG]')."""
    item: object
    min_len: int
    max_len: int
    names: str = ""

    def describe(self):
        count = (f"{self.min_len}" if self.min_len == self.max_len
                 else f"{self.min_len} to {self.max_len}")
        names = f" {self.names}" if self.names else ""
        return f"a list of {count} values{names}"

    def problem(self, value):
        if not isinstance(value, list) or not self.min_len <= len(value) <= self.max_len:
            return f"must be {self.describe()}, got {value!r}"
        return _first_item_problem([self.item] * len(value), value)


def _first_item_problem(specs, values):
    """'[i] problem' of the first list element its spec refuses, or None."""
    for i, (spec, v) in enumerate(zip(specs, values)):
        problem = spec.problem(v)
        if problem is not None:
            return f"[{i}] {problem}"
    return None


@dc.dataclass(frozen=True)
class Row:
    """A list whose positions have their own ranges (e.g. [time_s, volume_ml])."""
    items: tuple
    names: str

    def problem(self, value):
        if not isinstance(value, list) or len(value) != len(self.items):
            return f"must be {self.names}, got {value!r}"
        return _first_item_problem(self.items, value)


@dc.dataclass(frozen=True)
class MappingOf:
    """A mapping of known keys, each with its own range (checked as 'field.key')."""
    items: dict

    def problem(self, value):
        return None  # each key is checked as its own dotted field by the walk


FINITE = Range(-1e12, 1e12)  # the fallback for a numeric field the table lacks

_GRASPABLE = tuple(sorted(n for n, spec in OBJECTS.items() if not spec.welded))


def _positions(unit, limit, n=3, names="[x, y, z]"):
    return ListOf(Range(-limit, limit, unit), n, n, names)


def _speed(high=0.05):
    return Range(0, high, "m/s", low_open=True)


def _period():
    return Range(0.001, 1.0, "s")


def _force(high=10.0, low_open=True):
    return Range(0, high, "N", low_open=low_open)


def _displacement(high=1e-3):
    return Range(0, high, "m", low_open=True)


FIELD_RANGES = {
    "random_seed": Range(0, 2**32 - 1, integer=True),
    "duration_s": Range(0, 3600, "s", low_open=True),
    # Drake's SimulatorConfig. The plant is discrete, so the integrator only steps the
    # controllers' periodic events; the ranges keep it a real integrator. Not 'cenic':
    # Drake's CENIC integrator takes only a continuous plant (time_step 0), which the
    # station refuses.
    "simulator_config.integration_scheme": Choice(tuple(
        scheme for scheme in GetIntegrationSchemes() if scheme != "cenic")),
    "simulator_config.max_step_size": Range(0, 10, "s", low_open=True),
    "simulator_config.accuracy": Range(0, 1, low_open=True),
    "simulator_config.use_error_control": Choice((True, False)),
    "simulator_config.start_time": Choice((0.0,), "every experiment's schedule starts "
                                                  "at t = 0 s"),
    "simulator_config.target_realtime_rate": Range(0, 100),
    "simulator_config.publish_every_time_step": Choice((True, False)),
    # Drake's MultibodyPlantConfig: a discrete plant (the sensor reads the hydroelastic
    # pressure fields of a discrete SAP solve); 50 ms is twice the controllers' period.
    "plant_config.time_step": Range(0, 0.05, "s", low_open=True),
    "plant_config.use_sampled_output_ports": Choice((True, False)),
    "plant_config.penetration_allowance": Range(1e-6, 0.1, "m"),
    # Below ~1e-8 m/s the regularised friction is too stiff for the solver.
    "plant_config.stiction_tolerance": Range(1e-8, 0.1, "m/s"),
    "plant_config.contact_model": Choice(("hydroelastic", "hydroelastic_with_fallback"),
                                         "the sensor reads hydroelastic pressure fields"),
    "plant_config.discrete_contact_approximation": Choice(("lagged", "similar")),
    "plant_config.sap_near_rigid_threshold": Range(0, 10),
    "plant_config.contact_surface_representation": Choice(("polygon", "triangle")),
    "plant_config.adjacent_bodies_collision_filters": Choice((True, False)),
    # The scene: positions in the arm frame AG (mm), within the floor around the arm.
    # A name, a path or a URL, checked by reading the model (station/objects.py).
    "scene.object": Text(),
    "scene.object_position_mm": _positions("mm", 1000, 2, "[y_AG, z_AG]"),
    "scene.object_yaw_deg": Range(-180, 180, "deg"),
    "scene.object_mass_scale": Range(0.1, 10),
    # The parametric object: from a thin card the fingers still span to a tall bottle;
    # from a feather to what no grip of F2 holds; moduli from foam to well past metal
    # (Drake's compliant-hydroelastic range; rigid is a model file's choice).
    "scene.object_width_mm": Range(5, 150, "mm"),
    "scene.object_height_mm": Range(5, 300, "mm"),
    "scene.object_mass_kg": Range(0, 5, "kg", low_open=True),
    "scene.object_hydroelastic_modulus": Range(1e3, 1e10, "Pa"),
    "scene.object_friction": Range(0, 3, low_open=True),
    "scene.object_hunt_crossley_dissipation": Range(0, 100, "s/m"),
    "scene.object_stiffness": Choice(("", "soft", "medium", "hard"),
                                     "'' for the model's"),
    "scene.object_hydroelastic_margin_mm": Range(0, 10, "mm"),
    "scene.place_surface_height_mm": Range(0, 100, "mm"),
    "scene.place_table_position_mm": _positions("mm", 1000, 2, "[y_AG, z_AG]"),
    "scene.press_tilt_deg": Range(-60, 60, "deg"),
    "fingertip.hydroelastic_modulus": Range(1e3, 1e9, "Pa"),
    "fingertip.hunt_crossley_dissipation": Range(0, 100, "s/m"),
    "fingertip.friction": Range(0, 3, low_open=True),
    "fingertip.resolution_hint": Range(0.001, 0.05, "m"),
    "meshcat.show_contact_forces": Choice((True, False)),
    # The sensor: 100 ms in the papers; the controllers act on each sample.
    "sensor.period": Range(0.005, 1.0, "s"),
    "sensor.ring_polar_deg": ListOf(Range(0, 90, "deg"), 1, 10),
    "sensor.ring_counts": ListOf(Range(1, 64, integer=True), 1, 10),
    "sensor.ring_phase_deg": ListOf(Range(-360, 360, "deg"), 0, 10),
    "sensor.footprint_diameter_m": Range(1e-4, 0.01, "m"),
    "sensor.optics": MappingOf({
        "image_size_px": Range(16, 2000, "px", integer=True),
        "fov_mm": Range(0, 100, "mm", low_open=True),
        "background_level": Range(0, 255, integer=True),
        "read_noise_sigma": Range(0, 50),
        "spot_brightness": Range(0, 255, low_open=True),
        "spot_radius_max_mm": Range(0, 5, "mm", low_open=True),
        "collapse_force_N": _force(),
        "spot_edge_mm": Range(0, 5, "mm", low_open=True),
        "spot_tip_radius_mm": Range(0, 5, "mm", low_open=True),
        "contact_force_N": _force(),
        "shear_u_max_mm": Range(0, 5, "mm", low_open=True),
        "shear_force_scale_N": _force(),
        "pixel_threshold": Range(0, 255, low_open=True),
        "detection_threshold": Range(0, 1e4, low_open=True),
    }),
    "sensor.calibration_file": Text(),
    "sensor.contact_samples_per_edge": Range(1, 10, integer=True),
    "stiffness.soft_below": _force(low_open=False),
    "stiffness.hard_above": _force(low_open=False),
    "stiffness.velocity_ratios": ListOf(Range(0, 10, low_open=True), 3, 3,
                                        "(soft, medium, hard)"),
    "stiffness.progress_time": Range(0.01, 10, "s"),
    "finger_controller.period": _period(),
    "finger_controller.grasp_speed": _speed(),
    "finger_controller.repush_speed": _speed(),
    "finger_controller.loosen_speed": _speed(),
    "finger_controller.loosen_distance": Range(0, 0.05, "m", low_open=True),
    "finger_controller.hold_repush_distance": Range(0, 0.01, "m"),
    "finger_controller.contact_force": _force(),
    "finger_controller.contact_displacement": _displacement(),
    "finger_controller.soft_target_force": _force(),
    "finger_controller.firm_target_force": _force(),
    "finger_controller.max_force": _force(),
    "finger_controller.hold_max_force": _force(),
    "finger_controller.grip_margin": Range(0, 10),  # 0 turns the margin re-push off
    "finger_controller.release": Choice(finger_rules.RELEASE_RULES),
    "finger_controller.force_drop_fraction": Range(0, 1, low_open=True, high_open=True),
    "finger_controller.believed_place_surface_height_mm": Range(0, 100, "mm"),
    "finger_controller.grip": Choice(finger_rules.GRIP_RULES),
    "finger_controller.fixed_grip_force": _force(),
    "finger_controller.force_limit": Choice(finger_rules.FORCE_LIMITS),
    "finger_controller.force_lookahead_samples": Range(0, 10, "samples", low_open=True),
    "finger_controller.force_slowdown_band": _force(),
    "finger_controller.carry_contact": Choice(finger_rules.CARRY_CONTACT_RULES),
    "finger_controller.carry_clearance": Range(0, 0.1, "m", low_open=True),
    "finger_controller.carry_contact_samples": Range(1, 10, "samples", integer=True),
    "finger_controller.adaptive_grasp_force": _force(),
    "finger_controller.grip_force_cap": _force(),
    "finger_controller.adaptive_load_rise": Range(0, 0.05, "m", low_open=True),
    "finger_controller.sliding_min_rise": _force(),
    "finger_controller.sliding_shear_ratio": Range(0, 1, low_open=True),
    "finger_controller.too_heavy": Choice(finger_rules.TOO_HEAVY_RULES),
    "finger_controller.too_heavy_band": _force(),
    "finger_controller.grip_lost": Choice(finger_rules.GRIP_LOST_RULES),
    "finger_controller.force_limit_margin": Range(0, 1, "N"),
    "finger_controller.pivot": Choice(finger_rules.PIVOT_RULES),
    "finger_controller.hold_repush": Choice(finger_rules.HOLD_REPUSH_RULES),
    "finger_controller.pivot_offset": Range(0, 0.05, "m", low_open=True),
    "finger_controller.pivot_min_rise": Range(0, 0.05, "m", low_open=True),
    "finger_controller.pivot_max_rise": Range(0, 0.1, "m", low_open=True),
    "finger_controller.pivot_min_load": _force(),
    "finger_controller.max_regrasps": Range(0, 10, integer=True),
    "finger_controller.max_regrasp_shift": Range(0, 0.05, "m", low_open=True),
    "finger_controller.regrasp_open_distance": Range(0, 0.02, "m", low_open=True),
    "finger_controller.regrasp_shift_gain": Range(0, 2, low_open=True),
    "finger_controller.set_down_force_rise": _force(),
    "finger_controller.release_settle_samples": Range(0, 50, "samples", integer=True),
    "finger_controller.slip_threshold_grasp": _displacement(),
    "finger_controller.slip_threshold_release": _displacement(),
    "finger_controller.initial_fingertip_x_FG": _positions("m", 0.1, 2,
                                                           "[finger 1, finger 2] x_FG"),
    "finger_controller.min_fingertip_separation": Range(0, 0.1, "m"),
    "arm_trajectory.p_AG_initial": _positions("m", 1.0),
    "arm_trajectory.p_AG_A": _positions("m", 1.0),
    "arm_trajectory.p_AG_grasp": _positions("m", 1.0),
    "arm_trajectory.p_AG_B": _positions("m", 1.0),
    "arm_trajectory.p_AG_C": _positions("m", 1.0),
    "arm_trajectory.fast_speed": _speed(0.1),
    "arm_trajectory.slow_speed": _speed(0.1),
    "arm_trajectory.period": _period(),
    "arm_trajectory.release": Choice((True, False)),
    "arm_trajectory.carry_back_off": Range(0, 0.05, "m", low_open=True),
    "arm_trajectory.carry_raise_step": Range(0, 0.05, "m", low_open=True),
    "arm_trajectory.max_carry_raise": Range(0, 0.2, "m"),
    "stiffness_experiment.objects": ListOf(Choice(_GRASPABLE), 1, len(_GRASPABLE)),
    "weight_change.pours": ListOf(Row((Range(0, 3600, "s"),
                                       Range(0, 1000, "ml", low_open=True)),
                                      "[time_s, volume_ml]"), 1, 20),
    "weight_change.pour_duration_s": Range(0, 60, "s"),
    "push.where": Choice(("center", "edge")),
    "push.edge_point_O_mm": _positions("mm", 200),
    "push.direction_AG": _positions("", 1e3),
    "push.magnitude_N": _force(),
    "push.edge_magnitude_N": _force(),
    "push.start_s": Range(0, 3600, "s"),
    "push.ramp_s": Range(0, 600, "s"),
    "push.hold_s": Range(0, 3600, "s", low_open=True),
    "exploration.object.length": Range(0, 1, "m", low_open=True),
    "exploration.object.min_width": Range(0, 0.2, "m", low_open=True),
    "exploration.object.max_width": Range(0, 0.2, "m", low_open=True),
    "exploration.object.periods": Range(0, 20, low_open=True),
    "exploration.object.thickness": Range(0, 0.2, "m", low_open=True),
    "exploration.p_AG_FG_start": _positions("m", 1.0),
    "exploration.start_s": Range(0, 1, "m"),
    "exploration.explored_length": Range(0, 1, "m", low_open=True),
    "exploration.arm_speed": _speed(),
    "exploration.controller.period": _period(),
    "exploration.controller.lower_force": _force(low_open=False),
    "exploration.controller.upper_force": _force(),
    "exploration.controller.touch_displacement": _displacement(),
    "exploration.controller.repush_speed": _speed(),
    "exploration.controller.approach_speed": _speed(),
    "exploration.controller.min_width": Range(0, 0.2, "m"),
    "exploration.controller.dome_radius": Range(0, 0.05, "m", low_open=True),
    "exploration.controller.initial_fingertip_x_FG": _positions(
        "m", 0.1, 2, "[finger 1, finger 2] x_FG"),
}

# Fields checked elsewhere, not by a range: Drake parses and checks the directives.
EXEMPT = ("directives",)


def fields_of(schema):
    """(name, type) of a dataclass or a Drake config struct, or None for a leaf."""
    if dc.is_dataclass(schema):
        hints = typing.get_type_hints(schema)
        return [(f.name, hints[f.name]) for f in dc.fields(schema)]
    if hasattr(schema, "__fields__") and isinstance(schema.__fields__, tuple):
        return [(f.name, f.type) for f in schema.__fields__]
    return None


def leaf_fields(schema, path=""):
    """(dotted path, type) of every value field below `schema` (a dataclass or a Drake
    config struct): the leaves of the scenario tree."""
    for name, child in fields_of(schema) or ():
        dotted = f"{path}.{name}" if path else name
        if child is not ModelDirective and fields_of(child) is not None:
            yield from leaf_fields(child, dotted)
        else:
            yield dotted, child


def missing_entries(schema):
    """Dotted paths of the value fields below `schema` with no FIELD_RANGES entry."""
    return [path for path, _ in leaf_fields(schema)
            if path not in FIELD_RANGES and path not in EXEMPT]


def check_field_ranges(scenario):
    """Raise ScenarioError "'dotted.field' must be ..., got ..." for the first field of
    `scenario` outside its range (a field without an entry only when not finite)."""
    for path, _ in leaf_fields(type(scenario)):
        if path in EXEMPT:
            continue
        value = scenario
        for part in path.split("."):
            value = getattr(value, part)
        spec = FIELD_RANGES.get(path)
        if isinstance(spec, MappingOf):
            for key, item in value.items():
                known = spec.items.get(key)
                problem = (known or FINITE).problem(item)
                if problem is not None:
                    raise ScenarioError(f"'{path}.{key}' {problem}")
            continue
        if spec is None:
            if not isinstance(value, (int, float)) or isinstance(value, bool):
                continue
            spec = FINITE
        problem = spec.problem(value)
        if problem is not None:
            while problem.startswith("["):  # a list item: '<field>[i][j] must be ...'
                index, problem = problem.split(" ", 1)
                path += index
            raise ScenarioError(f"'{path}' {problem}")
