"""The stiffness comparison of seed 001 §III A (Fig. 4): the fingers grasp a hard
aluminium block and a soft paper box, and the classifier tells them apart from the
normal-force increment Delta F over 0.1 s at incipient grasp (soft < 0.08 N < hard).

One run simulates each object of `stiffness_experiment.objects` in turn (its own
diagram, `duration_s` each): the hand starts open around the object at the grasping
point, grasps, lifts it 30 mm and carries it (no release). Signals are stored per
object as '<object>.<signal>'.
"""

import dataclasses as dc

from tactile_drake.experiments.grasp_loop import run_grasp_diagram
from tactile_drake.experiments.runner import ENDED_BY_CAP, RunTiming
from tactile_drake.experiments.scenario import carry_scenario

NAME = "stiffness"


def default_scenario():
    """Grasp ends about 5-6 s in, the lift takes 4.6 s: 15 s per object."""
    return carry_scenario(duration_s=15.0)


def simulated_time_s(scenario):
    """One simulation of duration_s per object."""
    return len(scenario.stiffness_experiment.objects) * scenario.duration_s


def simulate_object(scenario, name, meshcat=None, progress=True):
    """One object's grasp: (signals, RunTiming)."""
    scenario = dc.replace(scenario, scene=dc.replace(scenario.scene, object=name))
    return run_grasp_diagram(f"{NAME}_{name}", scenario, meshcat, progress)


def simulate(scenario, meshcat=None, progress=True):
    """Simulate every object's grasp. Returns (signals, RunTiming of them all)."""
    signals, timings = {}, []
    for name in scenario.stiffness_experiment.objects:
        object_signals, timing = simulate_object(scenario, name, meshcat, progress)
        signals.update({f"{name}.{k}": v for k, v in object_signals.items()})
        timings.append(timing)
    return signals, RunTiming(sum(t.sim_time_s for t in timings),
                              sum(t.wall_time_s for t in timings), ENDED_BY_CAP)
