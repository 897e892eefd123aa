"""The import graph runs one way (DESIGN §8): every module of tactile_drake sits in one
layer, imports only from its own layer or those below, and no modules import each other
in a cycle. Read from the source with `ast`, so nothing is imported to check it."""

import ast
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent.parent / "tactile_drake"
SCRIPTS_DIR = PACKAGE_DIR.parent / "scripts"

# Bottom to top: each layer a folder of the package (its own `errors`, `typed_yaml`,
# `ranges` and `package_data` modules are the shared vocabulary of the base). A name is a
# module or a package prefix (every module under it).
LAYERS = (
    # No project imports but each other's: exceptions, typed YAML, field ranges, the
    # shipped folders, the arm's geometry, closed-form IK and the paper's frame chain.
    ("base", ("errors", "typed_yaml", "ranges", "package_data", "arm")),
    # Pure maths and thin LeafSystems.
    ("systems", ("sensor", "control")),
    # Plant, scene graph, models, objects and the instruments on the plant side.
    ("station", ("station",)),
    # The composite scenario, the experiment configs and builders, pours and profiles.
    ("experiments", ("experiments",)),
    # Metrics and figures from logged signals.
    ("analysis", ("analysis",)),
    # The Experiment records joining builders and analysis.
    ("runs", ("runs",)),
    # Sweeps call run_experiment.
    ("sweep", ("sweep",)),
    # Front ends: argument parsing only; the package itself may re-export anything.
    ("front ends", ("app", "")),
)
# The package root holds only these modules; everything else lives in a layer's folder.
ROOT_MODULES = ("", "errors", "typed_yaml", "ranges", "package_data")
# What analysis may read of the experiments layer: data, never a builder.
EXPERIMENT_DATA = ("experiments.scenario", "experiments.configs",
                   "experiments.exploration_config", "experiments.pours", "experiments.run_directory",
                   "experiments.sinusoid_profile")


def _module_name(path):
    parts = path.relative_to(PACKAGE_DIR).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _within(name, prefix):
    return prefix == "" and name == "" or prefix != "" and (
        name == prefix or name.startswith(prefix + "."))


def layer_of(name):
    """Index into LAYERS of a module name relative to tactile_drake ('' the package)."""
    matches = [(len(prefix), i) for i, (_, prefixes) in enumerate(LAYERS)
               for prefix in prefixes if _within(name, prefix)]
    return max(matches)[1] if matches else None


def _relative(name):
    """'tactile_drake.x.y' -> 'x.y', 'tactile_drake' -> '', anything else None."""
    if name == "tactile_drake":
        return ""
    return name[len("tactile_drake."):] if name.startswith("tactile_drake.") else None


def _project_imports(path, modules):
    """Modules of tactile_drake that the file at `path` imports (relative names)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names = [_relative(a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            module = _relative(node.module)
            if module is None:
                continue
            # `from tactile_drake.analysis import push_metrics` imports a submodule.
            names = [f"{module}.{a.name}".lstrip(".")
                     if f"{module}.{a.name}".lstrip(".") in modules else module
                     for a in node.names]
        else:
            continue
        found |= {n for n in names if n is not None}
    return found


def import_graph():
    paths = {_module_name(p): p for p in PACKAGE_DIR.rglob("*.py")}
    return {name: _project_imports(path, paths) for name, path in paths.items()}


def upward_imports(graph):
    """[(module, dependency)] where the dependency's layer is above the module's."""
    return [(m, d) for m, deps in sorted(graph.items()) for d in sorted(deps)
            if layer_of(d) > layer_of(m)]


def find_cycles(graph):
    """Every cycle met by a depth-first walk, as [a, b, ..., a]."""
    visiting, done, cycles = [], set(), []

    def visit(module):
        if module in visiting:
            cycles.append(visiting[visiting.index(module):] + [module])
        elif module not in done:
            visiting.append(module)
            for dep in sorted(graph.get(module, ())):
                visit(dep)
            visiting.pop()
            done.add(module)

    for module in sorted(graph):
        visit(module)
    return cycles


GRAPH = import_graph()


def test_every_module_has_a_layer():
    assert [name for name in GRAPH if layer_of(name) is None] == []


def test_the_folders_are_the_layers():
    folders = {prefix for _, prefixes in LAYERS for prefix in prefixes}
    misplaced = [name for name in GRAPH
                 if name not in ROOT_MODULES and name.split(".")[0] not in folders]
    assert misplaced == []
    assert all((PACKAGE_DIR / name.split(".")[0] / "__init__.py").exists()
               for name in GRAPH if "." in name)


def test_no_module_imports_from_a_layer_above():
    assert [f"{m} ({LAYERS[layer_of(m)][0]}) -> {d} ({LAYERS[layer_of(d)][0]})"
            for m, d in upward_imports(GRAPH)] == []


def test_no_import_cycles():
    assert find_cycles(GRAPH) == []


def test_analysis_reads_no_experiment_builder():
    wrong = [(m, d) for m, deps in sorted(GRAPH.items()) if _within(m, "analysis")
             for d in sorted(deps)
             if _within(d, "experiments") and d != "experiments" and d not in EXPERIMENT_DATA]
    assert wrong == []


def test_the_checks_find_what_they_look_for():
    # The graph is really read: the station imports its config, the CLI the registry.
    assert "station.config" in GRAPH["station.builder"]
    assert "runs.registry" in GRAPH["app.cli"]
    assert "analysis.push_metrics" in GRAPH["runs.registry"]
    assert upward_imports({"station.builder": {"experiments.scenario"},
                           "app.cli": {"station.builder"}}) == [
        ("station.builder", "experiments.scenario")]
    assert find_cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == [["a", "b", "c", "a"]]
    assert layer_of("no_such_module") is None


def test_scripts_do_not_reach_into_tests():
    for script in SCRIPTS_DIR.glob("*.py"):
        text = script.read_text()
        assert "sys.path" not in text and "conftest" not in text, script.name
