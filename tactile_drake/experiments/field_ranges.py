"""The valid range of every value field of the scenario, and one generic walk that
checks a Scenario against them before anything is built.

Our configs declare each field's range beside its default (tactile_drake/ranges.py);
Drake's config structs cannot: the simulator's are in the table below, the plant's with
the station's (station/config.py STATION_RANGES), and the sensor's config keeps its own
beside it (sensor/config.py SENSOR_RANGES). `field_ranges(Scenario)` joins them, keyed
by the field's dotted path: each field has one range, declared in one place.

Each range is finite and physically sensible for this arm, its sensor and its objects:
wide enough for every experiment's default and for reasonable studies, narrow enough that
a value inside it neither crashes Drake nor runs nonsense (a sensor period of inf, a
friction of 1e300). Cross-field rules (soft_below <= hard_above, the layout's ring
counts matching its angles, reachability) stay with each config's `validate()`.

A numeric field without a range is still refused when not finite, and
`missing_entries(Scenario)` lists it so the coverage test names it.
"""

import dataclasses as dc
import functools
import typing

from pydrake.multibody.parsing import ModelDirective
from pydrake.systems.analysis import GetIntegrationSchemes

from tactile_drake.errors import ScenarioError
from tactile_drake.ranges import FINITE, Choice, Range, field_message, spec_of
from tactile_drake.sensor.config import SENSOR_RANGES
from tactile_drake.station.config import STATION_RANGES

TABLE = {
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
    **STATION_RANGES,
    **{f"sensor.{name}": spec for name, spec in SENSOR_RANGES.items()},
}

# Fields checked elsewhere, not by a range: Drake parses and checks the directives.
EXEMPT = ("directives",)


def fields_of(schema):
    """(name, type, declared spec or None) of a dataclass's or a Drake config struct's
    fields, or None for a leaf."""
    if dc.is_dataclass(schema):
        hints = typing.get_type_hints(schema)
        return [(f.name, hints[f.name], spec_of(f)) for f in dc.fields(schema)]
    if hasattr(schema, "__fields__") and isinstance(schema.__fields__, tuple):
        return [(f.name, f.type, None) for f in schema.__fields__]
    return None


def leaf_fields(schema, path=""):
    """(dotted path, type, declared spec or None) of every value field below `schema` (a
    dataclass or a Drake config struct): the leaves of the scenario tree."""
    for name, child, spec in fields_of(schema) or ():
        dotted = f"{path}.{name}" if path else name
        if child is not ModelDirective and fields_of(child) is not None:
            yield from leaf_fields(child, dotted)
        else:
            yield dotted, child, spec


@functools.cache
def field_ranges(schema):
    """{dotted path: spec} of every value field below `schema` with a range, declared
    beside its default or in the table; ValueError if a field has both."""
    from_table = {path: TABLE[path] for path, _, _ in leaf_fields(schema)
                  if path in TABLE}
    declared = {path: spec for path, _, spec in leaf_fields(schema) if spec is not None}
    twice = sorted(set(from_table) & set(declared))
    if twice:
        raise ValueError(f"ranges declared twice (beside the default and in the "
                         f"table): {', '.join(twice)}")
    return {**from_table, **declared}


def missing_entries(schema):
    """Dotted paths of the value fields below `schema` with no range."""
    ranges = field_ranges(schema)
    return [path for path, _, _ in leaf_fields(schema)
            if path not in ranges and path not in EXEMPT]


def check_field_ranges(scenario):
    """Raise ScenarioError "'dotted.field' must be ..., got ..." for the first field of
    `scenario` outside its range (a field without one only when not finite)."""
    for path, _, _ in leaf_fields(type(scenario)):
        if path in EXEMPT:
            continue
        value = scenario
        for part in path.split("."):
            value = getattr(value, part)
        spec = field_ranges(type(scenario)).get(path)
        if spec is None:
            if not isinstance(value, (int, float)) or isinstance(value, bool):
                continue
            spec = FINITE
        message = field_message(path, spec, value)
        if message is not None:
            raise ScenarioError(message)
