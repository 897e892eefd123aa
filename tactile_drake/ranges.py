"""Valid values of a config field, declared once beside its default, and the one check
and message derived from them.

A config dataclass declares each value field with its range:

    @dc.dataclass
    class ArmTrajectoryConfig:
        period: float = ranged(0.025, 0.001, 1.0, "s")
        fast_speed: float = positive(0.0065, 0.1, "m/s")
        release: bool = chosen(True, (True, False))

`check_fields(config, "arm_trajectory")` then raises ScenarioError "'arm_trajectory.period'
must be a number within [0.001, 1] s, got inf" for the first field outside its range; a
config's `validate()` calls it and adds only the rules that join fields. The scenario's
walk (experiments/field_ranges.py) reads the same declarations, and the property tests
draw their values from them.
"""

import dataclasses as dc
import math

from tactile_drake.errors import ScenarioError

SPEC = "valid"  # the field-metadata key holding a field's spec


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
    """A list (or, built in code, a tuple) of min_len..max_len items, each valid for
    `item`; `names` says what each position means in the message (e.g. '[y_AG, z_AG]')."""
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
        if not isinstance(value, (list, tuple)) or not (
                self.min_len <= len(value) <= self.max_len):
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
        if not isinstance(value, (list, tuple)) or len(value) != len(self.items):
            return f"must be {self.names}, got {value!r}"
        return _first_item_problem(self.items, value)


@dc.dataclass(frozen=True)
class MappingOf:
    """A mapping of known keys, each with its own range (checked as 'field.key')."""
    items: dict

    def problem(self, value):
        return None  # each key is checked as its own dotted field


FINITE = Range(-1e12, 1e12)  # the fallback for a numeric field with no declared range


def specified(spec, **field_args):
    """A dataclass field, dc.field(**field_args), whose valid values `spec` states."""
    return dc.field(metadata={SPEC: spec}, **field_args)


def ranged(default, low, high, unit="", **flags):
    """A numeric field: its default and Range(low, high, unit, **flags)."""
    return specified(Range(low, high, unit, **flags), default=default)


def positive(default, high, unit=""):
    """A numeric field within (0, high]."""
    return ranged(default, 0, high, unit, low_open=True)


def chosen(default, values, why=""):
    """A field that is one of `values`."""
    return specified(Choice(tuple(values), why), default=default)


def listed(default, item, min_len, max_len=None, names=""):
    """A list field: its default (copied for each instance) and ListOf(item, ...)."""
    spec = ListOf(item, min_len, min_len if max_len is None else max_len, names)
    return specified(spec, default_factory=lambda: list(default))


def spec_of(field):
    """The spec a dataclass field declares, or None."""
    return field.metadata.get(SPEC)


def field_message(path, spec, value):
    """"'path' must be ..., got ..." if `value` is not valid for `spec` (a list item
    named 'path[i]'), else None. A MappingOf's keys are checked as 'path.key'."""
    if isinstance(spec, MappingOf):
        for key, item in value.items():
            message = field_message(f"{path}.{key}", spec.items.get(key) or FINITE, item)
            if message is not None:
                return message
        return None
    problem = spec.problem(value)
    if problem is None:
        return None
    while problem.startswith("["):  # a list item: '<field>[i][j] must be ...'
        index, problem = problem.split(" ", 1)
        path += index
    return f"'{path}' {problem}"


def check_fields(config, path):
    """Raise ScenarioError for the first field of the dataclass `config` outside the spec
    it declares, naming it as 'path.field'."""
    for field in dc.fields(config):
        spec = spec_of(field)
        if spec is not None:
            message = field_message(f"{path}.{field.name}", spec,
                                    getattr(config, field.name))
            if message is not None:
                raise ScenarioError(message)


def check_paths(root, ranges, prefix=""):
    """Raise ScenarioError for the first entry of `ranges` ({dotted path below `root`:
    spec}, for fields that cannot declare theirs, e.g. Drake's config structs) whose
    value is outside its spec, naming it as prefix + path."""
    for path, spec in ranges.items():
        value = root
        for part in path.split("."):
            value = getattr(value, part)
        message = field_message(prefix + path, spec, value)
        if message is not None:
            raise ScenarioError(message)
