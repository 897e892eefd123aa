"""The sudden weight change of seed 001 §III B (Fig. 6): the fingers grasp and lift an
empty paper cup (about 4 g), then water is poured in (60, 30 and 20 ml at 40, 55 and
70 s); the tactile sensors feel each pour as slip and the finger controller re-pushes
to tighten the grip, so the cup does not fall.

The pours really change the cup's mass in the plant (RigidBody.SetMass between steps;
its unit inertia and centre of mass stay those of the empty cup). The hand starts open
around the cup at the grasping point, grasps, lifts it 30 mm and holds it there (no
release), so it is held well before the first pour (the Table 1 approach and slow lift
would still be running then).
"""

import dataclasses as dc

from tactile_drake.errors import ScenarioError
from tactile_drake.experiments.grasp_loop import run_grasp_diagram
from tactile_drake.experiments.scenario import carry_scenario, check_grasped_object
from tactile_drake.experiments.pours import mass_schedule
from tactile_drake.station.config import SceneConfig, default_plant_config

NAME = "weight-change"


# The cup (60 mm tall, its centre 30 mm above the floor at x_AG = 210 mm) is pinched
# 12 mm above its centre of mass, as a cup is held near its rim: the two fingertips make
# a pivot, and a load hanging below it is stable, one balanced above it tips over.
CUP_GRASP_POINT_AG = (0.198, 0.250, -0.200)


def creep_free_plant_config():
    """The station's plant with friction that holds a static grip still (4 ms steps,
    triangle contact surfaces, 1 um/s stiction tolerance): Drake's regularised friction
    lets a held cup creep at a speed that shrinks with the step and the contact points'
    count (the settings measured: docs/experiments.md, weight-change)."""
    config = default_plant_config()
    config.time_step = 0.004
    config.contact_surface_representation = "triangle"
    config.stiction_tolerance = 1.0e-6
    return config


def default_scenario():
    """The cup on creep_free_plant_config, so that a held cup stays put and a pour is a
    real test of the grip; no hydroelastic margin on the cup (at 4 ms nothing chatters on
    the floor, and with the margin the cup fell at the 60 ml pour)."""
    scenario = carry_scenario(CUP_GRASP_POINT_AG, duration_s=85.0,
                              plant_config=creep_free_plant_config(),
                              scene=SceneConfig(object="paper_cup",
                                                object_hydroelastic_margin_mm=0.0))
    # Seed 001's grasp synthesis as Fig. 6 shows it: the classified grasp force and its
    # re-push on slip up to F2 on the measured force; the unknown-object rules (adaptive
    # grip, F2 margin and guard, grip lost, turning, centring) would change what the
    # pours test.
    scenario.finger_controller = dc.replace(
        scenario.finger_controller, grip="classified", force_limit_margin=0.0,
        force_guard="ignore", grip_lost="ignore", turning="ignore",
        release_fingers="either", centring="ignore")
    return scenario


def check_scenario(scenario):
    """Raise ScenarioError for settings that only the whole scenario shows wrong."""
    check_grasped_object(scenario, "weight change")
    for i, (time_s, _) in enumerate(scenario.weight_change.pours):
        if not 0 < time_s < scenario.duration_s:
            raise ScenarioError(f"'weight_change.pours[{i}]': pour time {time_s} s is "
                                f"outside the run (0, duration_s = {scenario.duration_s} s)")


def pour_events(scenario, station):
    """The pours as simulation events, (time_s, action(root context)) pairs: each sets
    the cup's mass in the plant to that of the cup and the water poured so far."""
    plant, body = station.plant, station.object_body

    def set_mass(mass_kg):
        return lambda context: body.SetMass(plant.GetMyMutableContextFromRoot(context),
                                            mass_kg)

    schedule = mass_schedule(body.default_mass(), scenario.weight_change.pours,
                             scenario.weight_change.pour_duration_s)
    return [(time_s, set_mass(mass_kg)) for time_s, mass_kg in schedule]


def simulate(scenario, meshcat=None, progress=True):
    """Simulate the grasp and the pours. Returns (signals, RunTiming)."""
    return run_grasp_diagram(NAME, scenario, meshcat, progress,
                             lambda builder, station, loggers: pour_events(scenario, station))
