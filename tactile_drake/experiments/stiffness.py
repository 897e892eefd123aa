"""The stiffness comparison of seed 001 §III A (Fig. 4): the fingers grasp a hard
aluminium block and a soft paper box, and the classifier tells them apart from the
normal-force increment Delta F over 0.1 s at incipient grasp (soft < 0.08 N < hard).

One run simulates each object of `stiffness_experiment.objects` in turn (its own
diagram, `duration_s` each): the hand starts open around the object at the grasping
point, grasps, lifts it 30 mm and carries it (no release). Signals are stored per
object as '<object>.<signal>'.
"""

import dataclasses as dc

from pydrake.systems.framework import DiagramBuilder

from tactile_drake.analysis import stiffness_figures, stiffness_metrics
from tactile_drake.experiments.configs import carry_scenario
from tactile_drake.experiments.grasp_loop import add_grasp_systems, simulate_grasp
from tactile_drake.experiments.runner import timing_metrics

NAME = "stiffness"


def default_scenario():
    """Grasp ends about 5-6 s in, the lift takes 4.6 s: 15 s per object."""
    return carry_scenario(duration_s=15.0)


def analyze(signals, scenario):
    """Metrics and figures from the logged signals alone (also `tactile-drake analyze`)."""
    metrics = {"experiment": NAME, **stiffness_metrics.compute(signals, scenario)}
    return metrics, lambda figures_dir: stiffness_figures.plot(signals, scenario,
                                                               figures_dir)


def simulate_object(scenario, name, meshcat=None, progress=True):
    """One object's grasp: (signals, wall_time_s)."""
    scenario = dc.replace(scenario, scene=dc.replace(scenario.scene, object=name))
    builder = DiagramBuilder()
    station, _, loggers = add_grasp_systems(builder, scenario, meshcat)
    diagram = builder.Build()
    diagram.set_name(f"{NAME}_{name}")
    return simulate_grasp(diagram, station, loggers, scenario, progress)


def run(scenario, meshcat=None, progress=True):
    """Simulate every object's grasp. Returns (signals, metrics, make_figures)."""
    signals, wall = {}, 0.0
    for name in scenario.stiffness_experiment.objects:
        object_signals, object_wall = simulate_object(scenario, name, meshcat, progress)
        signals.update({f"{name}.{k}": v for k, v in object_signals.items()})
        wall += object_wall
    metrics, make_figures = analyze(signals, scenario)
    runs = len(scenario.stiffness_experiment.objects)
    timing = timing_metrics(dc.replace(scenario, duration_s=runs * scenario.duration_s),
                            wall)
    return signals, {**metrics, **timing}, make_figures
