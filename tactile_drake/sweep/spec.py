"""The sweep spec: which experiment, on which base scenario, how many trials, which
scenario keys are drawn from which distributions, and the controller variants run on the
same draws (a paired design: trial i has the same scene for every variant).

Typed like the scenario (Drake's `yaml_load_typed`); each distribution is a tagged YAML
value, e.g. `scene.object_yaw_deg: !Uniform {min: -15, max: 15}`. A trial's values are a
pure function of (seed, trial index), so any worker count or completion order gives the
same samples. `!Grid {values: [...], every: N}` is the one distribution that is not random:
trial i takes values[(i // N) % len(values)], so grids with every 1 and every len(first)
enumerate their product; it takes no random numbers, so adding a grid leaves every other
key's draws as they were.
"""

import dataclasses as dc
import hashlib
import importlib.util
import json
import math
import sys
import typing
from pathlib import Path

import numpy as np
import yaml
from pydrake.common.yaml import yaml_dump_typed

from tactile_drake.errors import ScenarioError
from tactile_drake.experiments.scenario import parse_override  # one parser for both --set's
from tactile_drake.package_data import shipped_dir
from tactile_drake.typed_yaml import load_typed

SPECS_DIR = shipped_dir("sweeps")


class SweepSpecError(ScenarioError):
    """A sweep spec field or file is invalid; the message names it and what is valid."""


@dc.dataclass
class Uniform:
    """Uniform on [min, max]."""
    min: float = 0.0
    max: float = 1.0

    def bounds(self):
        return [self.min, self.max]

    def draw(self, rng):
        return float(rng.uniform(self.min, self.max))


@dc.dataclass
class Normal:
    """Normal(mean, std) clipped to [min, max] (clipping keeps every draw valid)."""
    mean: float = 0.0
    std: float = 1.0
    min: float = -math.inf
    max: float = math.inf

    def bounds(self):
        return [self.min, self.max]

    def draw(self, rng):
        return float(np.clip(rng.normal(self.mean, self.std), self.min, self.max))


@dc.dataclass
class LogUniform:
    """exp(Uniform(log min, log max)), min > 0: for scale-like keys (moduli, masses)."""
    min: float = 1.0
    max: float = 10.0

    def bounds(self):
        return [self.min, self.max]

    def draw(self, rng):
        return float(math.exp(rng.uniform(math.log(self.min), math.log(self.max))))


@dc.dataclass
class IntegerRange:
    """An integer in [min, max], both included, each equally likely."""
    min: int = 0
    max: int = 1

    def bounds(self):
        return [self.min, self.max]

    def draw(self, rng):
        return int(rng.integers(self.min, self.max, endpoint=True))


@dc.dataclass
class Choice:
    """One of `values` (each a YAML value: a name, a number or a list), equally likely."""
    values: list[str] = dc.field(default_factory=list)

    def parsed(self):
        return [yaml.safe_load(v) for v in self.values]

    def bounds(self):
        return self.parsed()

    def draw(self, rng):
        return self.parsed()[int(rng.integers(len(self.values)))]


@dc.dataclass
class Grid:
    """values[(trial index // every) % len(values)] (each a YAML value, as Choice's): a
    deterministic enumeration, drawn from the trial index, not from the rng."""
    values: list[str] = dc.field(default_factory=list)
    every: int = 1

    def parsed(self):
        return [yaml.safe_load(v) for v in self.values]

    def bounds(self):
        return self.parsed()

    def at(self, index):
        return self.parsed()[(index // self.every) % len(self.values)]


Distribution = typing.Union[Uniform, Normal, LogUniform, IntegerRange, Choice, Grid]
DISTRIBUTIONS = ("Uniform", "Normal", "LogUniform", "IntegerRange", "Choice", "Grid")


@dc.dataclass
class SweepSpec:
    """experiment: a registered experiment name (e.g. transfer).
    scenario_file: an optional base scenario YAML (relative to the spec's folder).
    overrides: `dotted.key=value` applied to every trial, after the file.
    trials: the number of sampled scenes; each runs once per variant.
    seed: the sweep's seed; trial i draws from numpy's SeedSequence([seed, i]).
    trial_timeout_s: a trial still running after this is stopped and recorded as a hang.
    parameters: dotted scenario key -> distribution, drawn per trial.
    variants: name -> overrides applied on top of the trial's draws (controller settings);
        at least one (`default: []` runs the scenario as it is).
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
    return {key: dist.at(index) if isinstance(dist, Grid) else dist.draw(rng)
            for key, dist in sorted(spec.parameters.items())}


def trial_overrides(spec, index, variant):
    """The `--set` overrides of one trial of one variant: the spec's, the draws, the
    variant's (last wins)."""
    draws = draw_trial(spec, index)
    return (list(spec.overrides) + [_override(k, v) for k, v in draws.items()]
            + list(spec.variants[variant]))


def spec_fingerprint(spec):
    """A hash of everything that decides the trials' rows (resume refuses another)."""
    return hashlib.sha256(dump_spec(spec).encode()).hexdigest()[:16]


def dump_spec(spec):
    return yaml_dump_typed(spec)


def resolve_spec_path(path_or_name):
    """A spec file, or the name of a shipped spec in sweeps/ (e.g. transfer-robustness)."""
    path = Path(path_or_name)
    if path.is_file():
        return path
    shipped = SPECS_DIR / f"{path_or_name}.yaml"
    if shipped.is_file():
        return shipped
    names = sorted(p.stem for p in SPECS_DIR.glob("*.yaml"))
    raise SweepSpecError(f"sweep spec '{path_or_name}' is neither a file nor a shipped "
                         f"spec; shipped: {', '.join(names)}")


def _check_keys(data, schema, where):
    known = {f.name for f in dc.fields(schema)}
    if not isinstance(data, dict):
        raise SweepSpecError(f"{where}: expected a mapping with keys {sorted(known)}")
    for key in data:
        if key not in known:
            raise SweepSpecError(f"unknown sweep spec key '{key}'; valid keys: "
                                 f"{', '.join(sorted(known))}")


def _check_values_are_text(data, where):
    """Drake reads a !Choice's or !Grid's values as strings (each YAML text, parsed when
    drawn), refusing an unquoted number with a bare type error; name it here instead."""
    parameters = data.get("parameters")
    for key, dist in (parameters.items() if isinstance(parameters, dict) else ()):
        values = dist.get("values") if isinstance(dist, dict) else None
        for i, value in enumerate(values if isinstance(values, list) else ()):
            if not isinstance(value, str):
                raise SweepSpecError(f"{where}: 'parameters.{key}.values[{i}]' is "
                                     f"{value!r}; write each value as quoted YAML text, "
                                     f"e.g. '{json.dumps(value)}'")


def load_spec(path_or_name, overrides=()):
    """The spec from a file (or a shipped name), then `dotted.key=value` overrides (as
    `--set` on the spec), validated for its own fields. The scenario-dependent checks
    (keys exist, every draw valid) are `check_spec`'s."""
    path = resolve_spec_path(path_or_name)
    text = path.read_text(encoding="utf-8")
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
    names = [f.name for f in dc.fields(dist)]
    if field not in names:
        raise SweepSpecError(f"--set {item}: a !{type(dist).__name__} has fields "
                             f"{', '.join(names)}")
    value = yaml.safe_load(raw)
    expected = type(getattr(dist, field))
    try:
        converted = [str(v) for v in value] if expected is list else expected(value)
        if expected is int and converted != value:  # int() would truncate 1.5 to 1
            raise ValueError(value)
        value = converted
    except (TypeError, ValueError):
        raise SweepSpecError(f"--set {item}: '{field}' must be a {expected.__name__}, "
                             f"got {raw!r}") from None
    setattr(dist, field, value)


def load_spec_text(text):
    """A spec from its dumped YAML (what a trial process receives)."""
    return _load_text(text, SweepSpec(), "sweep spec text")


def _load_text(text, defaults, source):
    return load_typed(text, SweepSpec, defaults, source,
                      lambda data: (_check_keys(data, SweepSpec, source),
                                    _check_values_are_text(data, source)), SweepSpecError,
                      f" (distributions: {', '.join('!' + d for d in DISTRIBUTIONS)})")


def _finite(value):
    return isinstance(value, (int, float)) and math.isfinite(value)


def _integer(value):
    return isinstance(value, int) and not isinstance(value, bool)


def validate_spec_fields(spec):
    """Raise SweepSpecError naming the first bad field of the spec itself."""
    if not (isinstance(spec.trials, int) and spec.trials >= 1):
        raise SweepSpecError(f"'trials' must be an integer >= 1, got {spec.trials}")
    if spec.seed < 0:
        raise SweepSpecError(f"'seed' must be >= 0, got {spec.seed}")
    if not (_finite(spec.trial_timeout_s) and spec.trial_timeout_s > 0):
        raise SweepSpecError(f"'trial_timeout_s' must be a positive number of seconds, "
                             f"got {spec.trial_timeout_s}")
    if not spec.variants:
        raise SweepSpecError("'variants' must name at least one variant (e.g. "
                             "default: [])")
    for i, plugin in enumerate(spec.plugins):
        if not Path(plugin).is_file():
            raise SweepSpecError(f"'plugins[{i}]': no such file '{plugin}'")
    for key, dist in spec.parameters.items():
        where = f"parameters.{key}"
        if isinstance(dist, (Choice, Grid)):
            if not dist.values:
                raise SweepSpecError(f"'{where}': !{type(dist).__name__} needs at least "
                                     "one value")
            if isinstance(dist, Grid) and not (_integer(dist.every) and dist.every >= 1):
                raise SweepSpecError(f"'{where}.every': !Grid needs an integer >= 1, "
                                     f"got {dist.every!r}")
            continue
        low, high = dist.bounds()
        if isinstance(dist, Normal):
            if not (_finite(dist.mean) and _finite(dist.std) and dist.std > 0):
                raise SweepSpecError(f"'{where}': !Normal needs a finite mean and std > 0")
            if not (_finite(low) and _finite(high)):
                raise SweepSpecError(f"'{where}': !Normal needs finite min and max to clip "
                                     "to (an unclipped normal leaves any valid range)")
        if not (_finite(low) and _finite(high) and low <= high):
            raise SweepSpecError(f"'{where}': needs finite min <= max, got [{low}, {high}]")
        if isinstance(dist, LogUniform) and not low > 0:
            raise SweepSpecError(f"'{where}': !LogUniform needs min > 0, got {low}")


def load_plugins(spec):
    """Import the spec's plugin files into this process (each once)."""
    for plugin in spec.plugins:
        name = "tactile_drake_sweep_plugin_" + hashlib.sha256(plugin.encode()).hexdigest()[:12]
        if name in sys.modules:
            continue
        module_spec = importlib.util.spec_from_file_location(name, plugin)
        module = importlib.util.module_from_spec(module_spec)
        sys.modules[name] = module
        module_spec.loader.exec_module(module)


def check_spec(spec, default_scenario, load_scenario):
    """Refuse a spec whose keys or draws the scenario would refuse, before any trial
    runs: for each parameter, each variant, the scenario is built with the parameter at
    each end of its range (each value of a choice), the others at their lower ends."""
    low_draws = {key: dist.bounds()[0] for key, dist in spec.parameters.items()}

    def build(draws, variant):
        overrides = (list(spec.overrides) + [_override(k, v) for k, v in draws.items()]
                     + list(spec.variants[variant]))
        return load_scenario(spec.scenario_file or None, overrides,
                             defaults=default_scenario())

    for variant in spec.variants:
        try:
            build(low_draws, variant)
        except ScenarioError as e:
            raise SweepSpecError(f"variant '{variant}': {e}") from None
        for key, dist in spec.parameters.items():
            for value in dist.bounds():
                try:
                    build({**low_draws, key: value}, variant)
                except ScenarioError as e:
                    raise SweepSpecError(f"'parameters.{key}' can draw {value!r}, which "
                                         f"the scenario refuses: {e}") from None
