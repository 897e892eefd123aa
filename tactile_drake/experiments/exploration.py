"""The contour exploration of seed 002 (Fig. 7): the sinusoidal wooden object is welded
between the fingers, the fingers touch it and keep their normal force between F1 and F2
while the arm slides the hand along the object at 0.5 mm/s, so the fingertip positions
trace the object's width.

    exploration_arm (25 ms) --p_AG_FG_desired--> arm_interface (25 ms, IK) --desired
    state--> plant;  exploration_controller (25 ms) --fingertip_targets--> arm_interface,
    --touched--> exploration_arm;  finger{1,2}_sensor (100 ms) --measured forces,
    displacements, sample index--> exploration_controller.

The object's mesh is generated at run time from the scenario's profile
(exploration.object) into a temporary directory, and added with two model directives
(the model, and its weld to the arm's AG frame) beside the scenario's own; no controller
reads the profile or the object's pose.
"""

import dataclasses as dc
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
from pydrake.common.schema import Transform
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.parsing import AddModel, AddWeld, ModelDirective
from pydrake.systems.framework import DiagramBuilder

from tactile_drake.arm import geometry as geo
from tactile_drake.control.arm_interface import ArmInterface
from tactile_drake.control.exploration import ExplorationController
from tactile_drake.control.exploration_arm import SLIDE_DIRECTION_AG, ExplorationArm
from tactile_drake.errors import ScenarioError
from tactile_drake.experiments.grasp_loop import (SENSORS, connect_arm_interface,
                                                  simulate_grasp)
from tactile_drake.experiments.runner import log_as_read, log_computed
from tactile_drake.experiments.scenario import Scenario
from tactile_drake.arm.kinematics import joint_targets
from tactile_drake.sensor.system import add_sensor
from tactile_drake.experiments.sinusoid_profile import sinusoid_obj
from tactile_drake.station.model_package import MODELS_DIR
from tactile_drake.station.builder import AddStation
from tactile_drake.station.config import SceneConfig
from tactile_drake.station.truth_probe import TruthProbe

OBJECT_MODEL_NAME = "sinusoid_object"
OBJECT_SDF = MODELS_DIR / "objects" / "sinusoid_object.sdf"  # the material, the mesh aside
# Upper bound on the time from the start to both fingers' touch (s), for the duration check.
TOUCH_MARGIN_S = 5.0


def default_scenario():
    """The full default slide (255 mm at 0.5 mm/s after a few seconds of approach), with
    no scene object or place table: this experiment adds its own object. A 3 mm dome
    mesh: at the default 5 mm its facets lie up to 0.2 mm inside the sphere, which the
    contour shows as a bias (the 10 mm slide: width error -0.57 mm mean at 5 mm, -0.23
    mm at 3 mm, the same at 2 mm; real-time factor 7.2 vs 6.0)."""
    scenario = Scenario(scene=SceneConfig(object="", place_surface_height_mm=0.0))
    scenario.fingertip.resolution_hint = 0.003
    scenario.duration_s = required_duration_s(scenario.exploration)
    return scenario


def required_duration_s(config):
    """Simulated time (s) the run needs: approach to touch, then the slide."""
    c = config.controller
    gap = 0.5 * (surface_gap_m(c) - config.object.profile().width(config.start_position))
    return round(float(gap / c.approach_speed + TOUCH_MARGIN_S
                       + config.explored_length / config.arm_speed), 1)


def surface_gap_m(controller):
    """Initial distance between the two dome surfaces (m)."""
    x1, x2 = controller.initial_fingertip_x_FG
    return x1 - x2 - 2 * controller.dome_radius


def X_AG_O(config):
    """Pose of the object's mesh frame O in AG: its length axis x_O along
    SLIDE_DIRECTION_AG, its width axis y_O along -y_AG (the closing direction x_FG of the
    grasp posture), its thickness axis z_O up (-x_AG); the centre line passes through
    p_AG_FG_start at start_position, half the thickness below the top."""
    x_O = np.asarray(SLIDE_DIRECTION_AG, dtype=float)
    z_O = np.array([-1.0, 0.0, 0.0])
    R_AG_O = RotationMatrix(np.column_stack([x_O, np.cross(z_O, x_O), z_O]))
    p_AG_O = (np.asarray(config.p_AG_FG_start, dtype=float) - config.start_position * x_O
              - 0.5 * config.object.thickness * z_O)
    return RigidTransform(R_AG_O, p_AG_O)


def write_object_model(config, directory):
    """Write the object's OBJ mesh (from the profile) and its SDF (the packaged
    sinusoid_object.sdf pointing at that mesh) into `directory`; return the SDF path."""
    directory = Path(directory)
    mesh = directory / "sinusoid_object.obj"
    mesh.write_text(sinusoid_obj(config.object.profile(), config.object.thickness))
    ET.register_namespace("drake", "http://drake.mit.edu")
    tree = ET.parse(OBJECT_SDF)
    for uri in tree.iter("uri"):
        uri.text = mesh.resolve().as_uri()
    sdf = directory / "sinusoid_object.sdf"
    tree.write(sdf, xml_declaration=True, encoding="unicode")
    return sdf


def object_directives(config, directory):
    """The two directives adding the object (generated into `directory`) and welding it
    to the arm's AG frame."""
    sdf = write_object_model(config, directory)
    return [ModelDirective(add_model=AddModel(name=OBJECT_MODEL_NAME, file=sdf.as_uri())),
            ModelDirective(add_weld=AddWeld(parent="arm::AG",
                                            child=f"{OBJECT_MODEL_NAME}::body",
                                            X_PC=Transform(X_AG_O(config))))]


def check_scenario(scenario):
    """Settings this experiment needs beyond Scenario validation (before building)."""
    if scenario.scene.object:
        raise ScenarioError("exploration adds its own object (exploration.object); "
                            f"scene.object must be '', got '{scenario.scene.object}'")
    need = required_duration_s(scenario.exploration)
    if scenario.duration_s < need:
        raise ScenarioError(
            f"'duration_s' = {scenario.duration_s} s is too short for "
            f"exploration.explored_length = {scenario.exploration.explored_length} m at "
            f"{scenario.exploration.arm_speed} m/s: set duration_s >= {need}")


def add_exploration_systems(builder, scenario, model_directory, meshcat=None):
    """Add the station with the generated object, two sensors, the exploration
    controller, the sliding arm, the IK interface, the truth probe and their loggers.
    Returns (station, systems by name, loggers by signal name)."""
    config = scenario.exploration
    station_config = dc.replace(
        scenario.station_config(),
        directives=scenario.directives + object_directives(config, model_directory))
    station = AddStation(builder, station_config, meshcat)
    plant = station.plant
    station.object_instance = plant.GetModelInstanceByName(OBJECT_MODEL_NAME)
    station.object_body = plant.GetBodyByName("body", station.object_instance)
    sensors = [add_sensor(builder, station, name, scenario.sensor,
                          seed=scenario.random_seed * 2 + k, meshcat=meshcat)
               for k, name in enumerate(SENSORS)]
    c = config.controller
    controller = builder.AddNamedSystem("exploration_controller", ExplorationController(
        c, num_elements=sensors[0].num_elements))
    arm = builder.AddNamedSystem("exploration_arm", ExplorationArm(config, c.period))
    x1, x2 = c.initial_fingertip_x_FG
    interface = builder.AddNamedSystem("arm_interface", ArmInterface(
        config.p_AG_FG_start, (x1, -x2), c.period))
    truth = builder.AddNamedSystem("truth", TruthProbe(station))

    for k, sensor in zip(geo.FINGER_NAMES, sensors):
        builder.Connect(sensor.GetOutputPort("measured_forces"),
                        controller.GetInputPort(f"finger{k}_element_forces"))
        builder.Connect(sensor.GetOutputPort("displacements"),
                        controller.GetInputPort(f"finger{k}_displacements"))
    builder.Connect(sensors[0].GetOutputPort("sample_index"),
                    controller.GetInputPort("sensor_sample"))
    builder.Connect(controller.GetOutputPort("touched"), arm.GetInputPort("touched"))
    connect_arm_interface(builder, station, interface, arm.GetOutputPort("p_AG_FG_desired"),
                          controller.GetOutputPort("fingertip_targets"))
    builder.Connect(plant.get_geometry_pose_output_port(),
                    truth.GetInputPort("geometry_poses"))
    builder.Connect(plant.get_contact_results_output_port(),
                    truth.GetInputPort("contact_results"))

    # As the grasp loop's: each system's outputs stamped when computed, the plant's
    # state and the truth as current when logged.
    period = scenario.sensor.period
    loggers = {"plant.arm_state": log_as_read(builder, plant.get_state_output_port(station.arm),
                                              period),
               "truth": log_as_read(builder, truth.GetOutputPort("truth"), period)}
    for name, sensor in zip(SENSORS, sensors):
        for port in ("measured_forces", "displacements", "true_loads", "true_wrench"):
            loggers[f"{name}.{port}"] = log_computed(builder, sensor.GetOutputPort(port),
                                                     period)
    for system, ports in ((controller, ("fingertip_targets", "flags", "touched")),
                          (arm, ("p_AG_FG_desired", "slide_distance"))):
        for port in ports:
            loggers[f"{system.get_name()}.{port}"] = log_computed(
                builder, system.GetOutputPort(port), c.period)
    systems = {"sensors": sensors, "exploration_controller": controller,
               "exploration_arm": arm, "arm_interface": interface, "truth": truth}
    return station, systems, loggers


def initial_arm_positions(scenario):
    """The arm's q at the start: the hand at p_AG_FG_start, the fingers at their initial
    x_FG."""
    config = scenario.exploration
    x1, x2 = config.controller.initial_fingertip_x_FG
    return joint_targets(np.asarray(config.p_AG_FG_start), x1, -x2)


def simulate(scenario, meshcat=None, progress=True):
    """Simulate the exploration. Returns (signals, RunTiming)."""
    q0 = initial_arm_positions(scenario)
    with tempfile.TemporaryDirectory(prefix="tactile_drake_exploration_") as directory:
        builder = DiagramBuilder()
        station, _, loggers = add_exploration_systems(builder, scenario, directory,
                                                      meshcat)
        diagram = builder.Build()
        diagram.set_name("exploration")
        return simulate_grasp(diagram, station, loggers, scenario, progress, q0=q0)
