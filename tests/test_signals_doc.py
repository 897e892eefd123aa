"""docs/signals.md is the code's: every logged signal of each built diagram has a row, and
each row's size and rate are the logger's."""

import re
import tempfile
from pathlib import Path

from pydrake.systems.framework import DiagramBuilder

from tactile_drake.experiments import exploration, push, squeeze_demo, transfer
from tactile_drake.experiments.grasp_loop import add_grasp_systems

DOC = Path(__file__).resolve().parent.parent / "docs" / "signals.md"
ROW = re.compile(r"^\| `([^`]+)` \| ([^|]+) \|.*\| (\d+) ms \|$")


def documented():
    """section heading -> {signal: (values per sample, period s)}."""
    sections, current = {}, None
    for line in DOC.read_text().splitlines():
        if line.startswith("## "):
            current = sections.setdefault(line[3:], {})
        elif (row := ROW.match(line)) and current is not None:
            name, shape, ms = row.groups()
            size = 1
            for n in re.findall(r"\d+", shape):
                size *= int(n)
            names = ([name.replace("{1,2}", k) for k in "12"] if "{1,2}" in name
                     else [name])
            current.update({n: (size, int(ms) / 1e3) for n in names})
    return sections


def logged(logs):
    return {name: (log.sink.get_input_port().size(), log.period_s)
            for name, log in logs.items()}


def grasp_loop_logs(scenario):
    builder = DiagramBuilder()
    station, _, logs = add_grasp_systems(builder, scenario)
    return builder, station, logs


def test_the_grasp_loop_and_the_push():
    sections = documented()
    _, _, logs = grasp_loop_logs(transfer.default_scenario())
    assert logged(logs) == sections["The grasp loop: transfer, stiffness, weight-change, push"]
    scenario = push.default_scenario()
    builder, station, logs = grasp_loop_logs(scenario)
    before = set(logs)
    push.add_pusher(builder, station, logs, scenario)
    assert {k: v for k, v in logged(logs).items() if k not in before} == sections[
        "push (beside the grasp loop's)"]


def test_the_exploration_and_the_demo():
    sections = documented()
    with tempfile.TemporaryDirectory() as directory:
        _, _, logs = exploration.add_exploration_systems(
            DiagramBuilder(), exploration.default_scenario(), directory)
    assert logged(logs) == sections["exploration"]
    _, _, logs, _ = squeeze_demo.build_squeeze_demo(squeeze_demo.default_scenario())
    assert logged(logs) == sections["demo"]

