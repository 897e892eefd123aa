"""The transfer experiment of seed 000 (Figs. 9-10) and seed 001 (Fig. 10): the arm brings
the fingers to an object at an arbitrary position, the fingers grasp it by touch,
classify its stiffness, hold it against slip while the arm moves it, and release it when
the slippage direction in AG says it touched the ground. No controller reads the
ground's height or the object's position (the wiring is experiments/grasp_loop.py).
"""

from tactile_drake.experiments.grasp_loop import run_grasp_diagram
from tactile_drake.experiments.scenario import Scenario, check_grasped_object

NAME = "transfer"


def default_scenario():
    return Scenario(duration_s=120.0)


def check_scenario(scenario):
    """Raise ScenarioError for settings that only the whole scenario shows wrong."""
    check_grasped_object(scenario, "transfer")


def simulate(scenario, meshcat=None, progress=True):
    """Simulate the transfer. Returns (signals, wall_time_s)."""
    return run_grasp_diagram(NAME, scenario, meshcat, progress)
