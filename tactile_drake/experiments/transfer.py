"""The transfer experiment of seed 000 (Figs. 9-10) and seed 001 (Fig. 10): the arm brings
the fingers to an object at an arbitrary position, the fingers grasp it by touch,
classify its stiffness, hold it against slip while the arm moves it, and release it when
the slippage direction in AG says it touched the ground. No controller reads the
ground's height or the object's position (the wiring is experiments/grasp_loop.py).

A run ends when its work is done: the arm is back at B after the release, or has halted
for good (an emergency stop, a blocked carry, a too heavy object set down and let go, a
lost grip), and the object lies still (`done_monitor`); `duration_s` is only a cap,
long enough for the slowest transfer the shipped sweeps have seen succeed (up to five
re-grasps of ~15 s each: a drawn 32 mm box, raised once and brought back down, ended at
256 s).
"""

import numpy as np
from pydrake.systems.framework import EventStatus

from tactile_drake.control.arm_trajectory import ArmPhase
from tactile_drake.experiments.grasp_loop import run_grasp_diagram
from tactile_drake.experiments.scenario import Scenario, check_grasped_object

NAME = "transfer"
DURATION_CAP_S = 300.0
STILL_SPEED = 0.5e-3  # m/s: the object counts as still below this speed
# How long it must stay still: the last second of the run, which the metrics read to
# judge it released on the ground (still, free of the fingers, carried by the surface).
STILL_FOR_S = 1.0


def default_scenario():
    return Scenario(duration_s=DURATION_CAP_S)


# The arm phases nothing follows: DONE (released, the fingers opened, back at B) and
# HALTED (the arm stopped where a finger's EMERGENCY_STOP, CARRY_CONTACT, GRIP_LOST or
# GAVE_UP, or a raise past max_carry_raise, came; it never moves again).
FINAL_PHASES = {ArmPhase.DONE: "released, and the object is still",
                ArmPhase.HALTED: "the arm halted, and the object is still"}


def done_monitor(station, systems):
    """A Simulator monitor that ends the run (EventStatus.ReachedTermination) once the arm
    trajectory is in a final phase (FINAL_PHASES: DONE, or HALTED for good) and the object
    has moved slower than STILL_SPEED for STILL_FOR_S. Before that phase it reads only
    the phase."""
    plant, body = station.plant, station.object_body
    arm = systems["arm_trajectory"]
    phase = arm.GetOutputPort("phase")
    still_since = None

    def monitor(root_context):
        nonlocal still_since
        reason = FINAL_PHASES.get(
            int(phase.Eval(arm.GetMyContextFromRoot(root_context))[0]))
        if reason is None:
            still_since = None
            return EventStatus.DidNothing()
        t = root_context.get_time()
        v_WO = plant.EvalBodySpatialVelocityInWorld(plant.GetMyContextFromRoot(root_context),
                                                    body).translational()
        if np.linalg.norm(v_WO) >= STILL_SPEED:
            still_since = None
        elif still_since is None:
            still_since = t
        elif t - still_since >= STILL_FOR_S - 1e-9:
            return EventStatus.ReachedTermination(arm, reason)
        return EventStatus.DidNothing()

    return monitor


def check_scenario(scenario):
    """Raise ScenarioError for settings that only the whole scenario shows wrong."""
    check_grasped_object(scenario, "transfer")


def simulate(scenario, meshcat=None, progress=True):
    """Simulate the transfer until its work is done or duration_s. Returns (signals,
    RunTiming)."""
    return run_grasp_diagram(NAME, scenario, meshcat, progress, done=done_monitor)
