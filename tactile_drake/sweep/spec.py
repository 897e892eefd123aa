"""The sweep spec: which experiment, on which base scenario, how many trials, which
scenario keys are drawn from which distributions, and the controller variants run on the
same draws (a paired design: trial i has the same scene for every variant).

Typed like the scenario (Drake's `yaml_load_typed`); each distribution is a tagged YAML
value, e.g. `scene.object_yaw_deg: !Uniform {min: -15, max: 15}`, and a mapping without
a tag is refused (Drake's loader would read it as the first kind). Where Drake has the
type it is Drake's (`pydrake.common.schema`):

    !Uniform {min, max}            Drake's Uniform: uniform on [min, max]
    !UniformDiscrete {values}      Drake's UniformDiscrete: one of the numbers, equally likely

and where Drake has none it is ours: `!Normal` (Drake's `Gaussian` has no clipping, and an
unclipped normal leaves every valid range), `!LogUniform`, `!IntegerRange`, `!Choice` (any
YAML value: names, lists; Drake's discrete kind holds numbers only) and `!Grid` (not
random). Every kind is drawn here with numpy from the sweep's seed, never with Drake's
`Sample`, so a trial's values are a pure function of (seed, trial index): any worker count
or completion order gives the same samples. `!Grid {values: [...], every: N}` takes trial
i's value values[(i // N) % len(values)], so grids with every 1 and every len(first)
enumerate their product; it takes no random numbers, so adding a grid leaves every other
key's draws as they were.

Bounds, checked before anything starts: 1 <= trials, trials x variants <= MAX_ROWS,
0 < trial_timeout_s <= MAX_TRIAL_TIMEOUT_S; variant names are file-name safe (they name
the trials' signal directories).
"""

import dataclasses as dc
import hashlib
import importlib.metadata
import importlib.util
import json
import math
import re
import reprlib
import sys
import typing
from pathlib import Path

import numpy as np
import yaml
from pydrake.common.schema import Uniform, UniformDiscrete
from pydrake.common.yaml import yaml_dump_typed

from tactile_drake.errors import ScenarioError
from tactile_drake.experiments.scenario import parse_override  # one parser for both --set's
from tactile_drake.package_data import shipped_dir
from tactile_drake.typed_yaml import StrictLoader, load_typed

SPECS_DIR = shipped_dir("sweeps")
MAX_ROWS = 100_000  # trials x variants: each row is one simulation
MAX_TRIAL_TIMEOUT_S = 86_400.0
VARIANT_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.-]{0,63}$")


class SweepSpecError(ScenarioError):
    """A sweep spec field or file is invalid; the message names it and what is valid."""


@dc.dataclass
class Normal:
    """Normal(mean, std) clipped to [min, max] (clipping keeps every draw valid)."""
    mean: float = 0.0
    std: float = 1.0
    min: float = -math.inf
    max: float = math.inf

    def draw(self, rng):
        return float(np.clip(rng.normal(self.mean, self.std), self.min, self.max))


@dc.dataclass
class LogUniform:
    """exp(Uniform(log min, log max)), min > 0: for scale-like keys (moduli, masses)."""
    min: float = 1.0
    max: float = 10.0

    def draw(self, rng):
        return float(math.exp(rng.uniform(math.log(self.min), math.log(self.max))))


@dc.dataclass
class IntegerRange:
    """An integer in [min, max], both included, each equally likely."""
    min: int = 0
    max: int = 1

    def draw(self, rng):
        return int(rng.integers(self.min, self.max, endpoint=True))


def _choose(values, rng):
    return values[int(rng.integers(len(values)))]


@dc.dataclass
class Choice:
    """One of `values` (each a YAML value: a name, a number or a list), equally likely."""
    values: list[str] = dc.field(default_factory=list)

    def parsed(self):
        return [yaml.safe_load(v) for v in self.values]

    def draw(self, rng):
        return _choose(self.parsed(), rng)


@dc.dataclass
class Grid:
    """values[(trial index // every) % len(values)] (each a YAML value, as Choice's): a
    deterministic enumeration, drawn from the trial index, not from the rng."""
    values: list[str] = dc.field(default_factory=list)
    every: int = 1

    def parsed(self):
        return [yaml.safe_load(v) for v in self.values]

    def at(self, index):
        return self.parsed()[(index // self.every) % len(self.values)]


# Drake's loader reads an untagged mapping as the first kind and dumps that kind without
# its tag; `dump_spec` writes the tag back and a user's spec must carry one.
Distribution = typing.Union[Uniform, Normal, LogUniform, IntegerRange, Choice, Grid,
                            UniformDiscrete]
KINDS = {kind.__name__: kind for kind in typing.get_args(Distribution)}
DISTRIBUTIONS = tuple(KINDS)


def field_types(kind):
    """name -> type of a distribution kind's fields (Drake's or ours)."""
    if dc.is_dataclass(kind):
        return {f.name: f.type for f in dc.fields(kind)}
    return {f.name: f.type for f in kind.__fields__}


def bounds(dist):
    """The values `check_spec` tries: [min, max], or every value of a discrete kind."""
    if isinstance(dist, (Choice, Grid)):
        return dist.parsed()
    if isinstance(dist, UniformDiscrete):
        return list(dist.values)
    return [dist.min, dist.max]


def draw(dist, rng):
    """One value of a random distribution, from numpy's rng (Drake's kinds too)."""
    if isinstance(dist, Uniform):
        return float(rng.uniform(dist.min, dist.max))
    if isinstance(dist, UniformDiscrete):
        return _choose(list(dist.values), rng)
    return dist.draw(rng)


@dc.dataclass
class SweepSpec:
    """experiment: a registered experiment name (e.g. transfer).
    scenario_file: an optional base scenario YAML (relative to the spec's folder).
    overrides: `dotted.key=value` applied to every trial, after the file.
    trials: the number of sampled scenes; each runs once per variant (at most MAX_ROWS
        rows in all).
    seed: the sweep's seed (>= 0); trial i draws from numpy's SeedSequence([seed, i]).
    trial_timeout_s: a trial still running this long after it started (its process up,
        its scenario loaded) is stopped and recorded as an error.
    parameters: dotted scenario key -> distribution, drawn per trial.
    variants: name -> a list of overrides applied on top of the trial's draws (controller
        settings); at least one (`default: []` runs the scenario as it is). Names are
        letters, digits, '_', '.' and '-'.
    plugins: Python files (relative to the spec's folder) imported by every process
        before it runs a trial, to register experiments of one's own
        (`tactile_drake.runs.registry.register`).
    """
    experiment: str = "transfer"
    scenario_file: str = ""
    overrides: list[str] = dc.field(default_factory=list)
    trials: int = 10
    seed: int = 0
    trial_timeout_s: float = 900.0
    parameters: dict[str, Distribution] = dc.field(default_factory=dict)
    variants: dict[str, list[str]] = dc.field(default_factory=dict)
    plugins: list[str] = dc.field(default_factory=list)

    def variant_names(self):
        return list(self.variants)


def _override(key, value):
    # JSON is valid YAML for numbers, strings and lists, and round-trips floats exactly.
    return f"{key}={json.dumps(value)}"


def draw_trial(spec, index):
    """key -> value of trial `index` (keys in sorted order, so reordering the spec's
    parameters does not change the draws). The random keys draw from one shared rng in
    that order and a Grid key is skipped on it (it reads the index), so adding or
    removing a grid does not shift the other keys' draws."""
    rng = np.random.default_rng(np.random.SeedSequence([spec.seed, index]))
    return {key: dist.at(index) if isinstance(dist, Grid) else draw(dist, rng)
            for key, dist in sorted(spec.parameters.items())}


def trial_overrides(spec, index, variant):
    """The `--set` overrides of one trial of one variant: the spec's, the draws, the
    variant's (last wins)."""
    draws = draw_trial(spec, index)
    return (list(spec.overrides) + [_override(k, v) for k, v in draws.items()]
            + list(spec.variants[variant]))


def _digest(data):
    return hashlib.sha256(data).hexdigest()[:16]


def _version(distribution):
    try:
        return importlib.metadata.version(distribution)
    except importlib.metadata.PackageNotFoundError:
        return "unknown"


def spec_inputs(spec):
    """What a trial's row depends on besides the code's behaviour: the spec, the contents
    of its scenario file and plugins, tactile-drake's and Drake's versions (a resume
    refuses a sweep directory started with other inputs). Each a short hash or version."""
    def contents(path):
        try:
            return _digest(Path(path).read_bytes())
        except OSError as e:
            raise SweepSpecError(f"cannot read '{path}': {e.strerror or e}") from None
    return {"spec": _digest(dump_spec(spec).encode()),
            "scenario_file": contents(spec.scenario_file) if spec.scenario_file else "",
            "plugins": {p: contents(p) for p in spec.plugins},
            "tactile_drake": _version("tactile-drake"), "drake": _version("drake")}


def dump_spec(spec):
    """The spec as YAML, every distribution tagged."""
    return _tag_untagged(yaml_dump_typed(spec))


def _tag_untagged(text):
    """`text` with each untagged distribution tagged !Uniform: Drake dumps the first kind
    of a union without its tag (also in spec.yaml files written before tags were
    required), and reads an untagged mapping as that kind."""
    root = yaml.compose(text, Loader=yaml.SafeLoader)
    if not isinstance(root, yaml.MappingNode):
        return text
    for key, value in root.value:
        if key.value == "parameters" and isinstance(value, yaml.MappingNode):
            for _, dist in value.value:
                if isinstance(dist, yaml.MappingNode) and dist.tag == _MAP_TAG:
                    dist.tag = "!Uniform"
    return yaml.serialize(root, Dumper=yaml.SafeDumper, width=90)


_MAP_TAG = "tag:yaml.org,2002:map"


def resolve_spec_path(path_or_name):
    """A spec file, or the name of a shipped spec in sweeps/ (e.g. transfer-robustness)."""
    path = Path(path_or_name)
    if path.is_file():
        return path
    shipped = SPECS_DIR / f"{path_or_name}.yaml"
    if "/" not in str(path_or_name) and shipped.is_file():
        return shipped
    names = sorted(p.stem for p in SPECS_DIR.glob("*.yaml"))
    raise SweepSpecError(f"sweep spec '{path_or_name}' is neither a file nor a shipped "
                         f"spec; shipped: {', '.join(names)}")


# --- the structure check: every field's kind, named, before Drake's loader -----------------

@dc.dataclass
class _Tagged:
    tag: str
    value: object


class _TaggedLoader(StrictLoader):
    """StrictLoader keeping each tag (`!Uniform {...}` -> _Tagged('Uniform', {...}))."""


def _construct_tagged(loader, suffix, node):
    if isinstance(node, yaml.MappingNode):
        return _Tagged(suffix, loader.construct_mapping(node, deep=True))
    if isinstance(node, yaml.SequenceNode):
        return _Tagged(suffix, loader.construct_sequence(node, deep=True))
    return _Tagged(suffix, loader.construct_scalar(node))


_TaggedLoader.add_multi_constructor("!", _construct_tagged)


def _short(value):
    if isinstance(value, _Tagged):
        return f"!{value.tag} {reprlib.repr(value.value)}"
    return reprlib.repr(value)


def _is_int(value):
    return isinstance(value, int) and not isinstance(value, bool)


def _is_number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _drake_reads(value, kind):
    """Whether Drake's loader reads `value` as `kind` (int, float or str): its rules take
    an int as a float, an integral float as an int, and text Python parses as a number
    (PyYAML reads `5.0e5` as text)."""
    if isinstance(value, bool) or kind is str:
        return isinstance(value, str) and kind is str
    if isinstance(value, str):
        try:
            kind(value)
        except ValueError:
            return False
        return True
    if kind is float:
        return isinstance(value, (int, float))
    return isinstance(value, int) or (isinstance(value, float) and value.is_integer())


_KIND_NAMES = {int: "an integer", float: "a number", str: "text"}


def _check_value(value, expected, where, source):
    """Refuse `value` unless it has the declared type `expected` (int, float, str or a
    list of one of them)."""
    if typing.get_origin(expected) is list:
        (item,) = typing.get_args(expected)
        if not isinstance(value, list):
            raise SweepSpecError(f"{source}: '{where}' must be a list, got {_short(value)}")
        for i, v in enumerate(value):
            if item is str and not isinstance(v, str):
                raise SweepSpecError(
                    f"{source}: '{where}[{i}]' is {_short(v)}; write each value as "
                    f"quoted YAML text, e.g. '{json.dumps(v, default=str)}'")
            _check_value(v, item, f"{where}[{i}]", source)
        return
    if not _drake_reads(value, expected):
        raise SweepSpecError(f"{source}: '{where}' must be {_KIND_NAMES[expected]}, got "
                             f"{_short(value)}")


def _check_distribution(key, value, source):
    where = f"parameters.{key}"
    kinds = ", ".join("!" + d for d in DISTRIBUTIONS)
    if not isinstance(value, _Tagged):
        if isinstance(value, dict):
            raise SweepSpecError(f"{source}: '{where}' has no tag; write the kind, e.g. "
                                 f"!Uniform {{min: 0, max: 1}} (kinds: {kinds})")
        raise SweepSpecError(f"{source}: '{where}' must be a tagged distribution, e.g. "
                             f"!Uniform {{min: 0, max: 1}}, got {_short(value)}")
    if value.tag not in KINDS:
        raise SweepSpecError(f"{source}: '{where}': unknown distribution !{value.tag} "
                             f"(kinds: {kinds})")
    fields = field_types(KINDS[value.tag])
    if not isinstance(value.value, dict):
        raise SweepSpecError(f"{source}: '{where}': !{value.tag} takes a mapping with "
                             f"keys {', '.join(fields)}, got {_short(value.value)}")
    for name, item in value.value.items():
        if name not in fields:
            raise SweepSpecError(f"{source}: '{where}': !{value.tag} has no key "
                                 f"{_short(name)}; its keys: {', '.join(fields)}")
        _check_value(item, fields[name], f"{where}.{name}", source)


def _check_structure(data, source):
    """Refuse unknown keys and values of the wrong kind, naming the field."""
    fields = {f.name: f.type for f in dc.fields(SweepSpec)}
    if not isinstance(data, dict):
        raise SweepSpecError(f"{source}: expected a mapping with keys {sorted(fields)}, "
                             f"got {_short(data)}")
    for key, value in data.items():
        if key not in fields:
            raise SweepSpecError(f"unknown sweep spec key {_short(key)}; valid keys: "
                                 f"{', '.join(sorted(fields))}")
        if key == "parameters":
            if not isinstance(value, dict):
                raise SweepSpecError(f"{source}: 'parameters' must be a mapping of "
                                     f"scenario keys to distributions, got {_short(value)}")
            for name, dist in value.items():
                if not (isinstance(name, str) and name.strip()):
                    raise SweepSpecError(f"{source}: 'parameters' key {_short(name)} is "
                                         "not a dotted scenario key")
                _check_distribution(name, dist, source)
        elif key == "variants":
            if not isinstance(value, dict):
                raise SweepSpecError(f"{source}: 'variants' must be a mapping of names to "
                                     f"lists of overrides, got {_short(value)}")
            for name, overrides in value.items():
                if not (isinstance(name, str) and VARIANT_NAME.match(name)):
                    raise SweepSpecError(
                        f"{source}: variant name {_short(name)}: use letters, digits, "
                        "'_', '.' and '-' (at most 64, not starting with '.' or '-')")
                if not isinstance(overrides, list):
                    raise SweepSpecError(
                        f"{source}: 'variants.{name}' must be a list of overrides, e.g. "
                        f"{name}: [\"key=value\"] (or [] for none), got {_short(overrides)}")
                _check_value(overrides, list[str], f"variants.{name}", source)
        else:
            _check_value(value, fields[key], key, source)


def _parse_for_check(text):
    return yaml.load(text, Loader=_TaggedLoader)


def load_spec(path_or_name, overrides=()):
    """The spec from a file (or a shipped name), then `dotted.key=value` overrides (as
    `--set` on the spec), validated for its own fields. The scenario-dependent checks
    (keys exist, every draw valid) are `check_spec`'s."""
    path = resolve_spec_path(path_or_name)
    try:
        text = path.read_bytes().decode("utf-8")
    except UnicodeDecodeError as e:
        raise SweepSpecError(f"sweep spec '{path}' is not UTF-8 text (byte {e.start}); is "
                             "it a YAML file?") from None
    except OSError as e:
        raise SweepSpecError(f"sweep spec '{path}' cannot be read: "
                             f"{e.strerror or e}") from None
    spec = _load_text(text, SweepSpec(), f"sweep spec '{path}'")
    for item in overrides:
        if item.startswith("parameters."):
            _override_parameter(spec, item)
        else:
            spec = _load_text(yaml.safe_dump(parse_override(item)), spec, f"--set {item}")
    if spec.scenario_file:
        spec.scenario_file = str((path.parent / spec.scenario_file).resolve())
    spec.plugins = [str((path.parent / p).resolve()) for p in spec.plugins]
    validate_spec_fields(spec)
    return spec


def _override_parameter(spec, item):
    """`--set parameters.KEY.FIELD=value`: KEY itself holds dots, so it is matched
    against the spec's parameters (the longest that fits), and FIELD set on its
    distribution, keeping its kind."""
    path, _, raw = item.partition("=")
    rest = path.removeprefix("parameters.")
    matches = [k for k in spec.parameters if rest.startswith(k + ".")]
    if not matches or not raw:
        raise SweepSpecError(f"--set {item}: expected parameters.KEY.FIELD=value with KEY "
                             f"one of {', '.join(sorted(spec.parameters)) or '(none)'}")
    key = max(matches, key=len)
    dist, field = spec.parameters[key], rest[len(key) + 1:]
    types = field_types(type(dist))
    if field not in types:
        raise SweepSpecError(f"--set {item}: a !{type(dist).__name__} has fields "
                             f"{', '.join(types)}")
    try:
        value = yaml.safe_load(raw)
    except yaml.YAMLError:
        raise SweepSpecError(f"--set {item}: the value is not valid YAML") from None
    expected = types[field]
    _check_value(value, expected, f"parameters.{key}.{field}", f"--set {item}")
    item_type = typing.get_args(expected)[0] if typing.get_origin(expected) is list else None
    setattr(dist, field, [item_type(v) for v in value] if item_type else expected(value))


def load_spec_text(text, source="sweep spec text"):
    """A spec from its dumped YAML (what a trial process receives, a sweep directory's
    spec.yaml; one written before tags were required has its !Uniform untagged)."""
    try:
        text = _tag_untagged(text)
    except yaml.YAMLError:
        pass  # _load_text names the YAML error
    return _load_text(text, SweepSpec(), source)


def _load_text(text, defaults, source):
    return load_typed(text, SweepSpec, defaults, source,
                      lambda data: _check_structure(_parse_for_check(text), source),
                      SweepSpecError,
                      f" (distributions: {', '.join('!' + d for d in DISTRIBUTIONS)})")


def _finite(value):
    return _is_number(value) and math.isfinite(value)


def _check_yaml_value(text, where):
    """A !Choice's or !Grid's value is YAML text; refuse one safe YAML cannot read."""
    try:
        yaml.safe_load(text)
    except yaml.YAMLError as e:
        problem = getattr(e, "problem", None) or str(e).splitlines()[0]
        raise SweepSpecError(f"'{where}': {reprlib.repr(text)} is not plain YAML "
                             f"({problem})") from None


def validate_spec_fields(spec):
    """Raise SweepSpecError naming the first bad field of the spec itself; the bounds on
    its size come first."""
    if not (_is_int(spec.trials) and spec.trials >= 1):
        raise SweepSpecError(f"'trials' must be an integer >= 1, got {spec.trials}")
    if not spec.variants:
        raise SweepSpecError("'variants' must name at least one variant (e.g. "
                             "default: [])")
    rows = spec.trials * len(spec.variants)
    if rows > MAX_ROWS:
        raise SweepSpecError(f"'trials' x variants is {spec.trials} x "
                             f"{len(spec.variants)} = {rows} rows; a sweep runs at most "
                             f"{MAX_ROWS}")
    if spec.seed < 0:
        raise SweepSpecError(f"'seed' must be >= 0, got {spec.seed}")
    if not (_finite(spec.trial_timeout_s) and 0 < spec.trial_timeout_s
            <= MAX_TRIAL_TIMEOUT_S):
        raise SweepSpecError(f"'trial_timeout_s' must be a number of seconds in (0, "
                             f"{MAX_TRIAL_TIMEOUT_S:g}], got {spec.trial_timeout_s}")
    for i, plugin in enumerate(spec.plugins):
        if not Path(plugin).is_file():
            raise SweepSpecError(f"'plugins[{i}]': no such file '{plugin}'")
    for key, dist in spec.parameters.items():
        where = f"parameters.{key}"
        if isinstance(dist, (Choice, Grid, UniformDiscrete)):
            if not len(dist.values):
                raise SweepSpecError(f"'{where}': !{type(dist).__name__} needs at least "
                                     "one value")
            if isinstance(dist, UniformDiscrete):
                if not all(_finite(v) for v in dist.values):
                    raise SweepSpecError(f"'{where}': !UniformDiscrete needs finite "
                                         f"values, got {list(dist.values)}")
                continue
            for i, value in enumerate(dist.values):
                _check_yaml_value(value, f"{where}.values[{i}]")
            if isinstance(dist, Grid) and not (_is_int(dist.every) and dist.every >= 1):
                raise SweepSpecError(f"'{where}.every': !Grid needs an integer >= 1, "
                                     f"got {dist.every!r}")
            continue
        low, high = bounds(dist)
        if isinstance(dist, Normal):
            if not (_finite(dist.mean) and _finite(dist.std) and dist.std > 0):
                raise SweepSpecError(f"'{where}': !Normal needs a finite mean and std > 0")
            if not (_finite(low) and _finite(high)):
                raise SweepSpecError(f"'{where}': !Normal needs finite min and max to clip "
                                     "to (an unclipped normal leaves any valid range)")
        if not (_finite(low) and _finite(high) and low <= high):
            raise SweepSpecError(f"'{where}': needs finite min <= max, got [{low}, {high}]")
        if isinstance(dist, Uniform) and not math.isfinite(high - low):
            raise SweepSpecError(f"'{where}': max - min must be finite, got "
                                 f"[{low}, {high}]")
        if isinstance(dist, LogUniform) and not low > 0:
            raise SweepSpecError(f"'{where}': !LogUniform needs min > 0, got {low}")
        if isinstance(dist, IntegerRange) and not (-2**63 <= low and high < 2**63):
            raise SweepSpecError(f"'{where}': !IntegerRange needs 64-bit bounds, got "
                                 f"[{low}, {high}]")


def _plugin_module_name(plugin):
    return "tactile_drake_sweep_plugin_" + hashlib.sha256(plugin.encode()).hexdigest()[:12]


def load_plugins(spec):
    """Import the spec's plugin files into this process (each once). A plugin that
    raises while it is imported (a syntax error, an experiment registered twice) is a
    SweepSpecError naming it."""
    for i, plugin in enumerate(spec.plugins):
        name = _plugin_module_name(plugin)
        if name in sys.modules:
            continue
        module_spec = importlib.util.spec_from_file_location(name, plugin)
        if module_spec is None:
            raise SweepSpecError(f"'plugins[{i}]' '{plugin}' is not a Python file")
        module = importlib.util.module_from_spec(module_spec)
        sys.modules[name] = module
        try:
            module_spec.loader.exec_module(module)
        except (Exception, SystemExit) as e:
            del sys.modules[name]
            message = " ".join(str(e).split())
            raise SweepSpecError(f"'plugins[{i}]' '{plugin}' failed to import: "
                                 f"{type(e).__name__}: {message}") from None


def check_spec(spec, default_scenario, load_scenario):
    """Refuse a spec whose scenario, keys or draws the trials would refuse, before any
    trial runs, naming the part at fault: the base scenario (scenario_file, then
    overrides) on its own; each parameter at each end of its range (each value of a
    discrete one), the others at their lower ends; then the same with each variant."""
    def build(draws, variant=None, overrides=None):
        overrides = (list(spec.overrides) if overrides is None else overrides) + [
            _override(k, v) for k, v in draws.items()] + (
            list(spec.variants[variant]) if variant else [])
        return load_scenario(spec.scenario_file or None, overrides,
                             defaults=default_scenario())

    for field, overrides in (("scenario_file", []), ("overrides", None)):
        try:
            build({}, overrides=overrides)
        except ScenarioError as e:
            raise SweepSpecError(f"'{field}': {e}") from None
    low_draws = {key: bounds(dist)[0] for key, dist in spec.parameters.items()}
    for variant in (None, *spec.variants):
        with_variant = f" with variant '{variant}'" if variant else ""
        try:
            build(low_draws, variant)
        except ScenarioError as e:
            if variant:
                raise SweepSpecError(f"variant '{variant}': {e}") from None
            raise SweepSpecError(f"'parameters': the lower ends together are refused: "
                                 f"{e}") from None
        for key, dist in spec.parameters.items():
            for value in bounds(dist):
                try:
                    build({**low_draws, key: value}, variant)
                except ScenarioError as e:
                    raise SweepSpecError(f"'parameters.{key}' can draw {value!r}, which "
                                         f"the scenario refuses{with_variant}: {e}") \
                        from None
