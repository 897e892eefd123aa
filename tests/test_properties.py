"""Property tests (Hypothesis) over the whole class of bad input, not its instances.

1. Every value field of the scenario (field_ranges(Scenario) walks them all) set to NaN,
   ±inf, 0, negatives, huge, tiny, its range's ends, wrong kinds or wrong list lengths:
   either validation refuses it with a ScenarioError naming that field, or it is accepted
   and (slow variant) a short run of it completes with finite signals. A value its
   declared range refuses is refused with the range's own words; one it accepts is refused
   only by a rule joining fields, never by a second statement of a range.
2. --out / --html paths of every awkward kind, and damaged run directories given to
   `analyze`: exit 0 or 2 with one line, never a traceback, and nothing the tool did not
   write is deleted.

Each test counts the cases it tried (printed with `pytest -s`; asserted non-zero)."""

import collections
import dataclasses as dc
import json
import math
import shutil

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from tactile_drake.experiments.runner import ENDED_BY_CAP, RunTiming
from tactile_drake.runs import registry
from tactile_drake.app.cli import main
from tactile_drake.errors import ScenarioError
from tactile_drake.experiments.field_ranges import field_ranges
from tactile_drake.experiments.scenario import Scenario, load_scenario
from tactile_drake.ranges import FINITE, Choice, ListOf, MappingOf, Range, Row
from tactile_drake.runs.registry import EXPERIMENTS, run_experiment
from tactile_drake.experiments.run_directory import PARTIAL_SUFFIX

from range_messages import RANGE_WORDS

COUNTS = collections.defaultdict(collections.Counter)
SPECIAL = [math.nan, math.inf, -math.inf, 0.0, -0.0, -1.0, 1e300, -1e300, 1e-300, -1e-300,
           1.0, 1e6, 2**64]


def _numbers(spec):
    ends = [spec.low, spec.high] if isinstance(spec, Range) else []
    return st.one_of(st.sampled_from(SPECIAL + ends),
                     st.floats(allow_nan=True, allow_infinity=True),
                     st.integers(-2**70, 2**70))


def _value(spec):
    """Values for one field: mostly bad, some valid (the range's ends)."""
    if isinstance(spec, ListOf):
        item = _value(spec.item)
        return st.one_of(st.lists(item, min_size=0, max_size=spec.max_len + 2),
                         item, st.just([]))
    if isinstance(spec, Row):
        return st.one_of(st.lists(st.one_of(*(_value(s) for s in spec.items)),
                                  min_size=0, max_size=len(spec.items) + 1))
    if isinstance(spec, Choice):
        return st.one_of(st.sampled_from(spec.values), st.text(max_size=8), _numbers(spec))
    if isinstance(spec, MappingOf):
        return st.dictionaries(st.sampled_from(sorted(spec.items)), _numbers(spec),
                               max_size=2)
    if isinstance(spec, Range):
        return _numbers(spec)
    return st.one_of(st.text(max_size=8), _numbers(spec))


RANGES = field_ranges(Scenario)
FIELDS = sorted(RANGES)
field_values = st.sampled_from(FIELDS).flatmap(
    lambda path: st.tuples(st.just(path), _value(RANGES[path])))


def _loads_unchanged(value):
    """Whether YAML gives `value` back as it is (so the range sees what was drawn)."""
    back = yaml.safe_load(yaml.safe_dump(value))
    return type(back) is type(value) and (back == value or back != back)


def _accepts(spec, value):
    """Whether the declared spec takes `value` (a mapping: each of its keys)."""
    if isinstance(spec, MappingOf):
        return isinstance(value, dict) and all(
            (spec.items.get(k) or FINITE).problem(v) is None for k, v in value.items())
    return spec.problem(value) is None


def _check_field(path, value, experiment, counts):
    """The scenario with `path` set to `value`, or None when refused naming the field
    (or, for a rule joining it to another field of its section, naming the section)."""
    counts["tried"] += 1
    override = f"{path}={yaml.safe_dump(value, default_flow_style=True).strip()}"
    override = override.removesuffix("...").strip()
    try:
        scenario = load_scenario(overrides=[override],
                                 defaults=EXPERIMENTS[experiment].default_scenario())
    except ScenarioError as e:
        message = str(e)
        if _accepts(RANGES[path], value) and _loads_unchanged(value):
            assert not RANGE_WORDS.search(message), f"{override}: in range, yet {e}"
        if path in message or path.split(".")[-1] in message:
            counts["refused naming the field"] += 1
        else:
            assert message.startswith(f"'{path.split('.')[0]}"), f"{override}: {e}"
            counts["refused by a rule of its section"] += 1
        return None
    counts["accepted"] += 1
    return scenario


@settings(max_examples=400, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(field_values, st.sampled_from(sorted(EXPERIMENTS)))
def _fields_are_refused_by_name_or_accepted(path_value, experiment):
    path, value = path_value
    _check_field(path, value, experiment, COUNTS["fields"])


def test_every_field_refuses_bad_values_by_name():
    _fields_are_refused_by_name_or_accepted()
    counts = COUNTS["fields"]
    print(f"\nfield property: {dict(counts)}")
    assert counts["tried"] >= 300 and counts["refused naming the field"] > 0
    assert counts["accepted"] > 0


@settings(max_examples=40, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(field_values, st.sampled_from(["demo", "transfer"]))
def _accepted_fields_run_with_finite_signals(path_value, experiment):
    path, value = path_value
    counts = COUNTS["fields, simulated"]
    scenario = _check_field(path, value, experiment, counts)
    assume(scenario is not None)  # the refused ones are the fast test's
    # At most 0.5 s, 2000 plant steps and 2 s paced by a target real-time rate: the
    # ranges accept a 1e-300 s step and a rate of 1e-300, each valid and endless.
    rate = scenario.simulator_config.target_realtime_rate
    scenario.duration_s = min(scenario.duration_s, 0.5,
                              2000 * scenario.plant_config.time_step,
                              2.0 * rate if rate > 0 else 0.5)
    try:
        registry.check_run(experiment, scenario)
    except ScenarioError:
        counts["refused by the experiment's check"] += 1
        return
    result = run_experiment(experiment, scenario, progress=False)
    counts["simulated"] += 1
    for name, values in result.signals.items():
        assert np.all(np.isfinite(values)), f"{path}={value!r}: {name} is not finite"


@pytest.mark.slow
def test_accepted_fields_run_with_finite_signals():
    _accepted_fields_run_with_finite_signals()
    print(f"\nsimulated field property: {dict(COUNTS['fields, simulated'])}")
    assert COUNTS["fields, simulated"]["tried"] > 0


# --- paths and damaged runs -----------------------------------------------------------------

OUT_KINDS = ("new", "nested new", "existing run", "non-run dir", "empty dir", "file",
             "under a file", "dot", "dotdot", "inner/..", "empty", "symlink", "/dev/null/x",
             "/proc", "foreign partial", "own partial", "root")
HTML_KINDS = (None, "new", "missing folder", "a directory", "under a file")


def _make_out(tmp, kind):
    (tmp / "afile").write_text("keep")
    (tmp / "notes").mkdir(exist_ok=True)
    (tmp / "notes" / "notes.txt").write_text("keep")
    if kind == "existing run":
        assert main(["run", "demo", "--quiet", "--out", str(tmp / "run")]) == 0
    if kind == "empty dir":
        (tmp / "run").mkdir()
    if kind in ("foreign partial", "own partial"):
        partial = tmp / ("run" + PARTIAL_SUFFIX)
        partial.mkdir()
        (partial / ("notes.txt" if kind == "foreign partial"
                    else ".tactile-drake-staging")).write_text("")
    if kind == "symlink":
        (tmp / "link").symlink_to(tmp / "notes")
    return {"new": tmp / "run", "nested new": tmp / "a" / "b" / "run",
            "existing run": tmp / "run", "non-run dir": tmp / "notes",
            "empty dir": tmp / "run", "file": tmp / "afile",
            "under a file": tmp / "afile" / "run", "dot": ".", "dotdot": "..",
            "inner/..": str(tmp / "notes") + "/..", "empty": "", "symlink": tmp / "link",
            "/dev/null/x": "/dev/null/x", "/proc": "/proc/no-such/run",
            "foreign partial": tmp / "run", "own partial": tmp / "run", "root": "/"}[kind]


def _make_html(tmp, kind):
    return {None: None, "new": tmp / "replay.html", "missing folder": tmp / "no" / "r.html",
            "a directory": tmp / "notes", "under a file": tmp / "afile" / "r.html"}[kind]


def _kept(tmp):
    return (tmp / "afile").read_text() == "keep" and \
        (tmp / "notes" / "notes.txt").read_text() == "keep"


@pytest.fixture
def stand_in(monkeypatch):
    """'demo' simulating nothing (so a case takes milliseconds)."""
    fake = dc.replace(
        EXPERIMENTS["demo"],
        simulate=lambda scenario, meshcat, progress: (
            {"x": np.zeros(2), "x.t": np.arange(2.0)}, RunTiming(1.0, 0.01, ENDED_BY_CAP)),
        analyze=lambda signals, scenario: {}, figures=lambda s, sc, d: None)
    monkeypatch.setitem(registry._EXPERIMENTS, "demo", fake)
    # A replay without starting Meshcat.
    monkeypatch.setattr(registry, "_start_meshcat", lambda meshcat, html: (
        None if html is None else type("M", (), {"StaticHtml": lambda self: "<html>"})()))


def test_out_and_html_paths(tmp_path_factory, monkeypatch, capsys, stand_in):
    counts = COUNTS["paths"]

    @settings(max_examples=120, deadline=None, database=None,
              suppress_health_check=[HealthCheck.function_scoped_fixture])
    @given(st.sampled_from(OUT_KINDS), st.sampled_from(HTML_KINDS), st.booleans())
    def case(out_kind, html_kind, overwrite):
        tmp = tmp_path_factory.mktemp("p")
        monkeypatch.chdir(tmp)
        out, html = _make_out(tmp, out_kind), _make_html(tmp, html_kind)
        capsys.readouterr()
        argv = ["run", "demo", "--quiet", "--out", str(out)]
        argv += ["--html", str(html)] if html is not None else []
        argv += ["--overwrite"] if overwrite else []
        rc = main(argv)
        err = capsys.readouterr().err.strip()
        counts["tried"] += 1
        counts[f"exit {rc}"] += 1
        assert rc in (0, 2), err
        assert "Traceback" not in err and err.count("\n") == 0, err
        assert _kept(tmp), f"{out_kind} / {html_kind}: deleted a file it did not write"
        if rc == 0:
            assert (tmp / "run" / "metrics.json").is_file() or \
                (tmp / "a" / "b" / "run" / "metrics.json").is_file()
        assert not any(p.name.endswith(PARTIAL_SUFFIX) and p.name != "run.partial"
                       for p in tmp.rglob("*")), "a partial file was left"
        shutil.rmtree(tmp)

    case()
    print(f"\npath property: {dict(counts)}")
    assert counts["tried"] >= 100 and counts["exit 0"] > 0 and counts["exit 2"] > 0


@pytest.fixture(scope="module")
def demo_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo") / "run"
    assert main(["run", "demo", "--quiet", "--out", str(out), "--set", "duration_s=0.3"]) == 0
    return out


DAMAGES = ("truncate signals", "random signals", "drop signal", "reshape signal",
           "corrupt metrics", "retitle experiment", "damage scenario", "remove file",
           "none")


def _damage(run, kind, rng, data):
    signals = run / "signals.npz"
    if kind == "truncate signals":
        raw = signals.read_bytes()
        signals.write_bytes(raw[:rng.integers(0, len(raw))])
    elif kind == "random signals":
        signals.write_bytes(rng.bytes(int(rng.integers(0, 5000))))
    elif kind in ("drop signal", "reshape signal"):
        arrays = dict(np.load(signals))
        name = data.draw(st.sampled_from(sorted(arrays)))
        if kind == "drop signal":
            del arrays[name]
        else:
            arrays[name] = rng.normal(size=int(rng.integers(0, 4)) * (1,) +
                                      (int(rng.integers(0, 5)),))
        np.savez(signals, **arrays)
    elif kind == "corrupt metrics":
        raw = (run / "metrics.json").read_bytes()
        cut = int(rng.integers(0, len(raw)))
        (run / "metrics.json").write_bytes(raw[:cut] + rng.bytes(3))
    elif kind == "retitle experiment":
        metrics = json.loads((run / "metrics.json").read_text())
        metrics["experiment"] = data.draw(st.sampled_from(sorted(EXPERIMENTS) + ["", "x"]))
        (run / "metrics.json").write_text(json.dumps(metrics))
    elif kind == "damage scenario":
        raw = (run / "scenario.yaml").read_bytes()
        cut = int(rng.integers(0, len(raw)))
        (run / "scenario.yaml").write_bytes(raw[:cut] + rng.bytes(int(rng.integers(0, 8))))
    elif kind == "remove file":
        (run / data.draw(st.sampled_from(["signals.npz", "metrics.json",
                                          "scenario.yaml"]))).unlink()


def test_analyze_damaged_runs(tmp_path_factory, capsys, demo_run):
    counts = COUNTS["damaged runs"]

    @settings(max_examples=120, deadline=None, database=None,
              suppress_health_check=[HealthCheck.function_scoped_fixture])
    @given(st.sampled_from(DAMAGES), st.integers(0, 2**32 - 1), st.booleans(), st.data())
    def case(kind, seed, partial, data):
        run = tmp_path_factory.mktemp("d") / ("run" + (PARTIAL_SUFFIX if partial else ""))
        shutil.copytree(demo_run, run)
        _damage(run, kind, np.random.default_rng(seed), data)
        capsys.readouterr()
        rc = main(["analyze", str(run)])
        err = capsys.readouterr().err.strip()
        counts["tried"] += 1
        counts[f"exit {rc}"] += 1
        assert rc in (0, 2), f"{kind}: {err}"
        assert "Traceback" not in err and err.count("\n") == 0, err
        if partial:
            assert rc == 2
        shutil.rmtree(run.parent)

    case()
    print(f"\ndamaged-run property: {dict(counts)}")
    assert counts["tried"] >= 100 and counts["exit 2"] > 0
