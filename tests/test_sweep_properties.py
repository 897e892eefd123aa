"""Property tests (Hypothesis) for the sweep, over the whole class of bad input:

1. Sweep specs with every field, every distribution tag (and none, and unknown ones),
   every variant shape, valid and not: `tactile-drake sweep` exits 0 or 2 with one line
   (the run itself stubbed), a refusal names the field or the file, and an accepted spec
   dumps and loads back to itself, draws inside its distributions, and every trial's
   scenario loads.
2. Damaged sweep directories (row log, table, record, spec, outputs, lock; one or two
   damages at a time) given to `analyze` and to `--resume`'s check: exit 0 or 2 with one
   line, never a hang; a refusal writes nothing; analyze never replaces a readable table
   with one holding fewer rows, and its summary is JSON.

No simulation: the 'faults' experiment of sweep_faults.py. Each test counts the cases it
tried (printed with `pytest -s`; asserted non-zero)."""

import collections
import json
import math
import os
import shutil
import signal
import socket

import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tactile_drake.app.cli import main
from tactile_drake.errors import RunDirectoryError, ScenarioError
from tactile_drake.experiments.run_directory import lock_file_of
from tactile_drake.sweep import execution
from tactile_drake.sweep import experiments_api as api
from tactile_drake.sweep.execution import (META_FILE, ROWS_FILE, SPEC_FILE, TABLE_FILE,
                                           check_directory, read_row_log, read_table)
from tactile_drake.sweep.spec import (DISTRIBUTIONS, KINDS, Choice, Grid, IntegerRange,
                                      LogUniform, Normal, Uniform, UniformDiscrete,
                                      draw_trial, dump_spec, field_types,
                                      load_spec_text, trial_overrides)
from test_sweep_reliability import FAULT_SPEC, FAULTS, make_sweep, snapshot, strict_json

COUNTS = collections.defaultdict(collections.Counter)
SPEC_FIELDS = ("experiment", "scenario_file", "overrides", "trials", "seed",
               "trial_timeout_s", "parameters", "variants", "plugins")


def _flow(value):
    """`value` as one line of YAML (JSON is YAML; NaN and infinities spelled as YAML)."""
    if isinstance(value, float) and not math.isfinite(value):
        return ".nan" if math.isnan(value) else (".inf" if value > 0 else "-.inf")
    if isinstance(value, list):
        return "[" + ", ".join(_flow(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{_flow(k)}: {_flow(v)}" for k, v in value.items()) + "}"
    return json.dumps(value)


NUMBERS = [0, 1, -1, 0.5, 2.5, 15, -15, 1e6, 1e300, -1e300, math.nan, math.inf, -math.inf,
           2**70, True, "3", "abc", None, [1, 2]]
TEXTS = ["paper_box", "wood_block", "1", "2.5", "[1, 2]", "anvil", "", "[unclosed",
         "!!python/object/apply:os.system ['true']", "{a: 1}", 5, None]
FIELD_VALUES = {float: NUMBERS, int: [0, 1, 2, 5, -3, 1.5, 2**64, "7", "x", True, None],
                list[str]: [["paper_box", "wood_block"], ["1", "2", "3"], ["-200", "-195"],
                            [], TEXTS, "paper_box", [[1]]],
                list[float]: [[0.5, 0.8], [1, 2, 3], [], [math.nan], ["a"], "1", [[1]]]}


def _distribution():
    """(YAML text of one distribution value) over every tag, none and unknown ones."""
    def tagged(tag):
        fields = field_types(KINDS[tag]) if tag in KINDS else {"k": float}
        items = st.dictionaries(
            st.sampled_from(sorted(fields) * 4 + ["nope"]),
            st.sampled_from(sorted(fields)).flatmap(
                lambda name: st.sampled_from(FIELD_VALUES[fields.get(name, float)])),
            max_size=len(fields) + 1)
        # Mostly complete, sensible ones, so that some specs are accepted.
        good = {"Uniform": {"min": 0.2, "max": 0.9}, "Normal": {
            "mean": 0.5, "std": 0.1, "min": 0.2, "max": 0.9},
            "LogUniform": {"min": 0.2, "max": 0.9}, "IntegerRange": {"min": 0, "max": 9},
            "Choice": {"values": ["paper_box", "wood_block"]},
            "Grid": {"values": ["paper_box", "wood_block"], "every": 2},
            "UniformDiscrete": {"values": [0.25, 0.5]}}.get(tag, {"k": 1})
        return _mostly(st.just(good), items, one_in=3).map(lambda d: f"!{tag} {_flow(d)}")
    return _mostly(
        _mostly(st.sampled_from(DISTRIBUTIONS), st.sampled_from(["Gamma", "uniform"]),
                one_in=10).flatmap(tagged),
        st.sampled_from(["{min: 0, max: 1}", "5", "[1, 2]", "paper_box", "null",
                         "!Uniform 5", "!Choice [a, b]"]), one_in=10)


# Keys of the faults experiment's default scenario, and some that are not.
PARAMETER_KEYS = ["fingertip.friction", "random_seed", "scene.object",
                  "scene.object_yaw_deg", "scene.object_position_mm[1]", "no.such_key",
                  "scene.object_position_mm[9]", "", "scene..x"]
GOOD_OVERRIDES = ["random_seed=0", "random_seed=5", "random_seed=6",
                  "scene.object=wood_block", "fingertip.friction=0.6"]
BAD_OVERRIDES = ["random_seed=-1", "nokey=1", "noequals", "fingertip.friction=.nan",
                 "scene.object=anvil", 5]


def _mostly(good, bad, one_in=5):
    """`good` but one time in `one_in` (about) `bad`."""
    return st.sampled_from([False] * (one_in - 1) + [True]).flatmap(
        lambda wrong: bad if wrong else good)


def _variants():
    shapes = _mostly(
        st.lists(st.sampled_from(GOOD_OVERRIDES), max_size=2).map(_flow),
        st.one_of(st.lists(st.sampled_from(BAD_OVERRIDES + GOOD_OVERRIDES), min_size=1,
                           max_size=2).map(_flow),
                  st.sampled_from(['"random_seed=0"', "{a: 1}", "5", "null", "[[1]]"])))
    names = _mostly(st.sampled_from(["ok", "b", "base.line", "x-1", "B_2"]),
                    st.sampled_from(["../x", "", ".hidden", "a b", "5", "-x"]))
    return _mostly(
        st.dictionaries(names, shapes, min_size=1, max_size=3).map(
            lambda d: "{" + ", ".join(f"{json.dumps(k)}: {v}" for k, v in d.items()) + "}"),
        st.sampled_from(["{}", "[ok]", '"ok"', "5"]), one_in=10)


def _field(name):
    """(YAML text of one top-level field's value), valid ones most often."""
    plugin = json.dumps(str(FAULTS))
    choices = {  # (good, bad)
        "experiment": (['"faults"'], ['"transfer"', '""', '"nope"', "5", "[faults]"]),
        "scenario_file": (['""', '"base.yaml"'], ['"missing.yaml"', '"broken.yaml"', '"."',
                                                  "3"]),
        "trials": (["1", "2", "3", "3.0"], ["0", "-1", "1000000000", "1.5", '"3"', "true",
                                            "null", "abc"]),
        "seed": (["0", "7", str(2**64)], ["-1", '"x"', "1.5", "[]"]),
        "trial_timeout_s": (["5", "900", "1e3"], ["0", "-1", "1e300", ".nan", ".inf",
                                                  '"x"', "true"]),
        "plugins": ([f"[{plugin}]"], ["[]", '["missing.py"]', '["raises.py"]',
                                      f'"{FAULTS}"', "[5]"]),
    }
    if name == "overrides":
        return _mostly(st.lists(st.sampled_from(["duration_s=0.01", "random_seed=2"]),
                                max_size=2).map(_flow),
                       st.one_of(st.lists(st.sampled_from(BAD_OVERRIDES + GOOD_OVERRIDES),
                                          min_size=1, max_size=2).map(_flow),
                                 st.sampled_from(['"duration_s=0.01"', "{a: 1}", "5"])))
    if name == "parameters":
        keys = _mostly(st.sampled_from(PARAMETER_KEYS[:5]), st.sampled_from(PARAMETER_KEYS))
        return _mostly(
            st.dictionaries(keys, _distribution(), min_size=1, max_size=3).map(
                lambda d: "{" + ", ".join(f"{json.dumps(k)}: {v}" for k, v in d.items())
                + "}"),
            st.sampled_from(["{}", "[]", "5", "null"]), one_in=10)
    if name == "variants":
        return _variants()
    good, bad = choices[name]
    return _mostly(st.sampled_from(good), st.sampled_from(bad), one_in=6)


def _rarely(strategy, one_in):
    """Hypothesis leans to the first of a sampled list: the common case goes first."""
    return st.sampled_from([False] * (one_in - 1) + [True]).flatmap(
        lambda yes: strategy if yes else st.none())


@st.composite
def spec_texts(draw):
    lines = []
    for name in SPEC_FIELDS:
        required = name in ("experiment", "plugins", "variants")  # else a transfer spec
        if draw(st.sampled_from([True] * 9 + [False] if required else [True, False])):
            lines.append(f"{name}: {draw(_field(name))}")
    extra = draw(_rarely(st.sampled_from(["trails", "variant", "Seed"]), 20))
    if extra:
        lines.append(f"{extra}: 1")
    if draw(_rarely(st.just(True), 20)) and lines:
        lines.append(lines[0])  # a key given twice
    return "\n".join(lines) + "\n"


@pytest.fixture(scope="module")
def spec_folder(tmp_path_factory):
    folder = tmp_path_factory.mktemp("specs")
    (folder / "base.yaml").write_text("duration_s: 0.01\nrandom_seed: 0\n")
    (folder / "broken.yaml").write_text("duration_s: -5\n")
    (folder / "raises.py").write_text("raise RuntimeError('broken plugin')\n")
    return folder


def _in_bounds(dist, value):
    if isinstance(dist, (Choice, Grid)):
        return value in dist.parsed()
    if isinstance(dist, UniformDiscrete):
        return value in list(dist.values)
    if isinstance(dist, IntegerRange):
        return isinstance(value, int) and dist.min <= value <= dist.max
    assert isinstance(dist, (Uniform, Normal, LogUniform))
    return dist.min <= value <= dist.max


def test_sweep_specs_are_refused_by_name_or_run(spec_folder, capsys, monkeypatch):
    counts = COUNTS["specs"]
    ran = []
    monkeypatch.setattr(execution, "run_sweep",
                        lambda spec, *args, **kwargs: ran.append(spec) or pd.DataFrame())

    @settings(max_examples=300, deadline=None, database=None,
              suppress_health_check=[HealthCheck.function_scoped_fixture,
                                     HealthCheck.too_slow])
    @given(spec_texts())
    def case(text):
        path = spec_folder / "spec.yaml"
        path.write_text(text)
        ran.clear()
        capsys.readouterr()
        rc = main(["sweep", str(path), "--out", str(spec_folder / "out"), "--quiet"])
        err = capsys.readouterr().err.strip()
        counts["tried"] += 1
        counts[f"exit {rc}"] += 1
        assert rc in (0, 2), f"{text}\n{err}"
        if rc == 2:
            assert "Traceback" not in err and err.count("\n") == 0, err
            assert err.startswith("tactile-drake: error: "), err
            named = [n for n in SPEC_FIELDS + ("variant", "sweep spec", "plugins[")
                     if n in err] or [str(path)] * (str(path) in err)
            assert named, f"{text}\n{err}"
            counts["refused naming " + ("the file" if named[0] == str(path)
                                        else "a field")] += 1
            return
        (spec,) = ran
        again = load_spec_text(dump_spec(spec))
        assert dump_spec(again) == dump_spec(spec), text
        for index in range(min(spec.trials, 3)):
            draws = draw_trial(spec, index)
            assert draws == draw_trial(again, index)
            for key, value in draws.items():
                assert _in_bounds(spec.parameters[key], value), (text, key, value)
            for variant in spec.variants:
                api.load_trial_scenario(spec, trial_overrides(spec, index, variant))
        counts["accepted"] += 1
        counts["accepted with parameters"] += bool(spec.parameters)

    case()
    print(f"\nsweep spec property: {dict(counts)}")
    assert counts["tried"] >= 300 and counts["accepted with parameters"] > 10
    assert counts["refused naming a field"] > 50


# --- damaged sweep directories -------------------------------------------------------------

def _special(path, kind):
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)
    else:
        path.unlink(missing_ok=True)
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "socket":
        server = socket.socket(socket.AF_UNIX)
        server.bind(str(path))
        server.close()
    elif kind == "directory":
        path.mkdir()
        (path / "inside").write_text("keep")
    elif kind == "symlink":
        path.symlink_to(path.parent.parent / "elsewhere.txt")


LINES = ["12345", '{"foo": 1}', "[]", "null", '"x"', "", "{",
         '{"trial": 0, "variant": "ok", "success": true}',
         '{"trial": -1, "variant": "ok", "success": true}',
         '{"trial": 0, "variant": "nope", "success": false}',
         '{"trial": 1, "variant": "wood", "success": "yes"}',
         '{"trial": 2.5, "variant": "wood", "success": true}',
         '{"trial": true, "variant": "ok", "success": true}',
         '{"trial": 0, "variant": "ok", "success": true, "cause": null}']
DAMAGES = ("log: truncate", "log: append bytes", "log: insert line", "log: delete line",
           "log: repeat line", "log: shuffle", "log: empty", "log: remove", "log: special",
           "log: not UTF-8", "table: truncate", "table: random bytes", "table: remove",
           "table: drop column", "table: repeat rows", "table: drop rows",
           "table: trial as text", "table: special", "record: truncate", "record: remove",
           "record: variants", "record: special", "spec: truncate", "spec: fewer trials",
           "spec: untag", "spec: remove", "spec: special", "output: special",
           "output: remove", "figures: file", "figures: symlink", "lock: stale",
           "lock: foreign", "none")


def _damage(out, kind, data):
    rng = data.draw(st.randoms(use_true_random=False))
    log, table, record, spec = (out / ROWS_FILE, out / TABLE_FILE, out / META_FILE,
                                out / SPEC_FILE)
    what, _, how = kind.partition(": ")
    special = data.draw(st.sampled_from(["fifo", "socket", "directory", "symlink"])) \
        if how == "special" else None
    target = {"log": log, "table": table, "record": record, "spec": spec}.get(what)
    if how == "special":
        _special(target or out / data.draw(st.sampled_from(["summary.json", "report.md"])),
                 special)
    elif how == "remove":
        (target or out / data.draw(st.sampled_from(["summary.json", "report.md"]))).unlink(
            missing_ok=True)
    elif how == "truncate":
        raw = target.read_bytes() if target.is_file() else b""
        target.write_bytes(raw[:rng.randrange(len(raw) + 1)])
    elif kind in ("log: append bytes", "table: random bytes", "log: not UTF-8"):
        raw = target.read_bytes() if how != "random bytes" and target.is_file() else b""
        target.write_bytes(raw + (b"\xff\xfe\n" if how == "not UTF-8"
                                  else rng.randbytes(rng.randrange(1, 200))))
    elif what == "log" and log.is_file():
        lines = log.read_bytes().splitlines()
        if how == "insert line":
            lines.insert(rng.randrange(len(lines) + 1),
                         data.draw(st.sampled_from(LINES)).encode())
        elif how == "delete line" and lines:
            del lines[rng.randrange(len(lines))]
        elif how == "repeat line" and lines:
            lines.insert(rng.randrange(len(lines)), rng.choice(lines))
        elif how == "shuffle":
            rng.shuffle(lines)
        elif how == "empty":
            lines = []
        log.write_bytes(b"".join(line + b"\n" for line in lines))
    elif what == "table" and table.is_file():
        try:
            frame = pd.read_parquet(table)
        except Exception:
            return
        if how == "drop column":
            frame = frame.drop(columns=[data.draw(st.sampled_from(list(frame.columns)))])
        elif how == "repeat rows":
            frame = pd.concat([frame, frame.iloc[:rng.randrange(1, 3)]])
        elif how == "drop rows":
            frame = frame.iloc[rng.randrange(len(frame)):]
        elif how == "trial as text":
            frame["trial"] = frame["trial"].astype(str)
        frame.to_parquet(table, index=False)
    elif kind == "record: variants" and record.is_file():
        record.write_text(json.dumps({"variants": data.draw(st.sampled_from(
            [["wood", "ok"], ["ok"], ["ok", "wood", "x"], "ok", [1, 2], []]))}))
    elif kind == "spec: fewer trials" and spec.is_file():
        spec.write_text(spec.read_text().replace("trials: 3", "trials: 2"))
    elif kind == "spec: untag" and spec.is_file():
        spec.write_text(spec.read_text().replace("!Choice", ""))
    elif what == "figures":
        _special(out / "figures", None)
        if how == "file":
            (out / "figures").write_text("not a folder")
        else:
            (out.parent / "elsewhere").mkdir(exist_ok=True)
            (out / "figures").symlink_to(out.parent / "elsewhere")
    elif kind == "lock: stale":
        lock_file_of(out).write_text("tactile-drake writer pid 999999\n")
    elif kind == "lock: foreign":
        lock_file_of(out).write_text("someone's notes\n")


def _pairs_of_readable_table(out, spec):
    try:
        table = read_table(out, spec)
    except (RunDirectoryError, ScenarioError):
        return None
    return set(zip(table["trial"], table["variant"]))


class _Hang(Exception):
    pass


def _alarm(signum, frame):
    raise _Hang("analyze or resume blocked (a FIFO read?)")


@pytest.fixture(scope="module")
def good_sweep(tmp_path_factory):
    return make_sweep(tmp_path_factory.mktemp("good"), FAULT_SPEC)


def test_damaged_sweep_directories(tmp_path_factory, capsys, good_sweep):
    spec, good = good_sweep
    counts = COUNTS["damaged sweeps"]
    previous = signal.signal(signal.SIGALRM, _alarm)

    @settings(max_examples=250, deadline=None, database=None,
              suppress_health_check=[HealthCheck.function_scoped_fixture,
                                     HealthCheck.too_slow])
    @given(st.lists(st.sampled_from(DAMAGES), min_size=1, max_size=2), st.data())
    def case(kinds, data):
        root = tmp_path_factory.mktemp("d")
        out = root / "sweep"
        shutil.copytree(good, out, symlinks=True)
        for kind in kinds:
            _damage(out, kind, data)
        before = snapshot(out)
        before_pairs = _pairs_of_readable_table(out, spec)
        capsys.readouterr()
        signal.alarm(30)
        try:
            rc = main(["analyze", str(out)])
        finally:
            signal.alarm(0)
        err = capsys.readouterr().err.strip()
        counts["tried"] += 1
        counts[f"analyze exit {rc}"] += 1
        assert rc in (0, 2), f"{kinds}: {err}"
        assert "Traceback" not in err and err.count("\n") == 0, err
        if rc == 2:
            assert snapshot(out) == before, f"{kinds}: a refused analyze wrote: {err}"
        else:
            after = _pairs_of_readable_table(out, spec)
            assert after is not None and after >= (before_pairs or set()), kinds
            assert strict_json(out / "summary.json")["rows"] == len(after)
        signal.alarm(30)
        try:
            done = check_directory(spec, out, resume=True)
        except (RunDirectoryError, ScenarioError) as e:
            assert "\n" not in str(e)
            counts["resume refused"] += 1
        else:
            counts["resume accepted"] += 1
            assert all(0 <= t < spec.trials and v in spec.variants for t, v in done)
            assert read_row_log(out, spec)[1] is None  # whole again
        finally:
            signal.alarm(0)
        assert not [p for p in root.rglob("*.partial")], kinds
        shutil.rmtree(root)

    try:
        case()
    finally:
        signal.signal(signal.SIGALRM, previous)
    print(f"\ndamaged-sweep property: {dict(counts)}")
    assert counts["tried"] >= 250 and counts["analyze exit 2"] > 50
    assert counts["analyze exit 0"] > 10
