"""Draw the transfer's diagram (docs/diagram.svg, docs/diagram.png): every system and
port as Drake's GetGraphvizString gives them, the loggers left out (docs/signals.md lists
what they log) and the plant's unconnected ports too. Needs Graphviz's `dot`
(`apt-get install graphviz`); nothing else in the project does.

    python scripts/draw_diagram.py [--out docs]
"""

import argparse
import re
import shutil
import subprocess
from pathlib import Path

from pydrake.systems.framework import DiagramBuilder

from tactile_drake.experiments import transfer
from tactile_drake.experiments.grasp_loop import add_grasp_systems

DOCS = Path(__file__).resolve().parent.parent / "docs"


def transfer_diagram():
    """The transfer's diagram as the experiment builds it, without its loggers."""
    builder = DiagramBuilder()
    _, _, logs = add_grasp_systems(builder, transfer.default_scenario())
    for log in logs.values():
        builder.RemoveSystem(log.sink)
    diagram = builder.Build()
    diagram.set_name("transfer")
    return diagram


def without_unconnected_rows(dot, node_ids):
    """The dot text with the port rows of the nodes `node_ids` that no edge uses removed
    (a row holding the '(split)' cell stays; its row span is set to the rows kept)."""
    used = set(re.findall(r"(s\d+(?:in|out)?):([uy]\d+)", " ".join(
        line for line in dot.splitlines() if "->" in line)))
    out, node, row, rows, first = [], None, None, 0, 0
    for line in dot.splitlines(keepends=True):
        if (start := re.match(r"(s\d+(?:in|out)?) \[", line)):
            node, rows, first = start.group(1), 0, len(out)
        if node in node_ids and line.startswith("<TR>") and row is None:
            row = [line]
            continue
        if row is not None:
            row.append(line)
            if line.startswith("</TR>"):
                text = "".join(row)
                port = re.search(r'PORT="([uy]\d+)"', text)
                if port is None or (node, port.group(1)) in used or "ROWSPAN" in text:
                    out.append(text)
                    rows += port is not None
                row = None
            continue
        if line.startswith(">];") and node in node_ids:
            out[first:] = [re.sub(r'ROWSPAN="\d+"', f'ROWSPAN="{rows}"', t)
                           if "(split)" in t else t for t in out[first:]]
            node = None
        out.append(line)
    return "".join(out)


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=DOCS, help="folder for diagram.svg/png")
    args = parser.parse_args()
    if shutil.which("dot") is None:
        parser.error("Graphviz's `dot` is not installed (apt-get install graphviz)")
    diagram = transfer_diagram()
    dot = diagram.GetGraphvizString(options={"plant/split": "I/O"})
    plant_nodes = set(re.findall(r"^(s\d+(?:in|out)) \[", dot, re.M))  # only it is split
    dot = without_unconnected_rows(dot, plant_nodes)
    for fmt in ("svg", "png"):
        target = args.out / f"diagram.{fmt}"
        subprocess.run(["dot", f"-T{fmt}", "-Gdpi=80", "-o", str(target)], input=dot,
                       text=True, check=True)
        print(f"wrote {target}")


if __name__ == "__main__":
    main()
