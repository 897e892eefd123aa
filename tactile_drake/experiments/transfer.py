"""The transfer experiment of seed 000 (Figs. 9-10) and seed 001 (Fig. 10): the arm brings
the fingers to an object at an arbitrary position, the fingers grasp it by touch,
classify its stiffness, hold it against slip while the arm moves it, and release it when
the slippage direction in AG says it touched the ground. No controller reads the
ground's height or the object's position (the wiring is experiments/grasp_loop.py).
"""

from pydrake.systems.framework import DiagramBuilder

from tactile_drake.analysis import transfer_figures, transfer_metrics
from tactile_drake.experiments.grasp_loop import add_grasp_systems, simulate_grasp
from tactile_drake.experiments.runner import timing_metrics
from tactile_drake.scenario import Scenario


def default_scenario():
    return Scenario(duration_s=120.0)


def analyze(signals, scenario):
    """Metrics and figures from the logged signals alone (also `tactile-drake analyze`)."""
    metrics = {"experiment": "transfer", "object": scenario.scene.object,
               **transfer_metrics.compute(signals, scenario)}
    return metrics, lambda figures_dir: transfer_figures.plot(signals, scenario, figures_dir)


def run(scenario, meshcat=None, progress=True):
    """Simulate the transfer. Returns (signals, metrics, make_figures)."""
    builder = DiagramBuilder()
    station, _, loggers = add_grasp_systems(builder, scenario, meshcat)
    diagram = builder.Build()
    diagram.set_name("transfer")
    signals, wall = simulate_grasp(diagram, station, loggers, scenario, progress)
    metrics, make_figures = analyze(signals, scenario)
    return signals, {**metrics, **timing_metrics(scenario, wall)}, make_figures
