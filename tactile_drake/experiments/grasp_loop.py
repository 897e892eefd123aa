"""The tactile grasp loop shared by the grasp experiments (transfer, stiffness, weight
change, push): station, two optical tactile sensors, stiffness classifier, finger
controller, arm trajectory, IK interface, ground-truth probe, and their loggers.

    arm_trajectory (25 ms) --p_AG_FG_desired--> arm_interface (25 ms, IK) --desired
    state--> plant;  finger_controller (25 ms) --fingertip_targets--> arm_interface;
    finger{1,2}_sensor (100 ms) --measured forces, displacements--> finger_controller,
    stiffness_classifier (100 ms);  handshake: arm_command <-> finger status.
"""

import numpy as np
from pydrake.systems.framework import DiagramBuilder

from tactile_drake.arm import geometry as geo
from tactile_drake.control.arm_interface import ArmInterface
from tactile_drake.control.arm_trajectory import ArmTrajectory
from tactile_drake.control.finger_controller import FingerController
from tactile_drake.control.stiffness import StiffnessClassifier
from tactile_drake.experiments.runner import (collect_signals, log_as_read, log_computed,
                                              simulate_diagram)
from tactile_drake.arm.kinematics import joint_targets
from tactile_drake.sensor.system import add_sensor
from tactile_drake.station.builder import AddStation
from tactile_drake.station.truth_probe import TruthProbe

SENSORS = geo.SENSOR_NAMES
TRUTH_LOG_PERIOD = 0.05  # the probe is Python: 20 Hz resolves contact events


def connect_arm_interface(builder, station, interface, p_AG_FG_desired, fingertip_targets):
    """Task-space targets into the IK interface, the interface between plant and PD."""
    builder.Connect(p_AG_FG_desired, interface.GetInputPort("p_AG_FG_desired"))
    builder.Connect(fingertip_targets, interface.GetInputPort("fingertip_targets"))
    builder.Connect(station.plant.get_state_output_port(station.arm),
                    interface.GetInputPort("arm_state"))
    builder.Connect(interface.GetOutputPort("desired_state"),
                    station.plant.get_desired_state_input_port(station.arm))


def add_grasp_systems(builder, scenario, meshcat=None):
    """Add the station and the whole tactile grasp loop to `builder`; return
    (station, systems by name, loggers by signal name)."""
    station = AddStation(builder, scenario.station_config(), meshcat)
    plant = station.plant
    sensors = [add_sensor(builder, station, name, scenario.sensor,
                          seed=scenario.random_seed * 2 + k, meshcat=meshcat)
               for k, name in enumerate(SENSORS)]
    layout = scenario.sensor.make_layout()
    classifier = builder.AddNamedSystem("stiffness_classifier", StiffnessClassifier(
        scenario.stiffness, num_elements=layout.n_elements))
    fingers = builder.AddNamedSystem("finger_controller", FingerController(
        layout.theta, layout.phi, scenario.finger_controller))
    arm = builder.AddNamedSystem("arm_trajectory", ArmTrajectory(scenario.arm_trajectory))
    x1, x2 = scenario.finger_controller.initial_fingertip_x_FG
    interface = builder.AddNamedSystem("arm_interface", ArmInterface(
        scenario.arm_trajectory.p_AG_initial, (x1, -x2), scenario.finger_controller.period))

    for k, sensor in zip(geo.FINGER_NAMES, sensors):
        forces = sensor.GetOutputPort("measured_forces")
        builder.Connect(forces, classifier.GetInputPort(f"finger{k}_element_forces"))
        builder.Connect(forces, fingers.GetInputPort(f"finger{k}_element_forces"))
        builder.Connect(sensor.GetOutputPort("displacements"),
                        fingers.GetInputPort(f"finger{k}_displacements"))
    builder.Connect(sensors[0].GetOutputPort("sample_index"),
                    fingers.GetInputPort("sensor_sample"))
    builder.Connect(fingers.GetOutputPort("classify_request"),
                    classifier.GetInputPort("grasping"))
    for name in ("stiffness_class", "velocity_ratio"):
        builder.Connect(classifier.GetOutputPort(name), fingers.GetInputPort(name))
    builder.Connect(arm.GetOutputPort("arm_command"), fingers.GetInputPort("arm_command"))
    builder.Connect(arm.GetOutputPort("p_AG_FG_desired"), fingers.GetInputPort("p_AG_FG"))
    builder.Connect(fingers.GetOutputPort("status"), arm.GetInputPort("finger_status"))
    builder.Connect(fingers.GetOutputPort("grasp_offset_AG"),
                    arm.GetInputPort("grasp_offset_AG"))
    connect_arm_interface(builder, station, interface, arm.GetOutputPort("p_AG_FG_desired"),
                          fingers.GetOutputPort("fingertip_targets"))
    for name in ("R_AG_FG", "finger_joint_angles"):
        builder.Connect(interface.GetOutputPort(name), fingers.GetInputPort(name))
    truth = builder.AddNamedSystem("truth", TruthProbe(station))
    builder.Connect(plant.get_geometry_pose_output_port(),
                    truth.GetInputPort("geometry_poses"))
    builder.Connect(plant.get_contact_results_output_port(),
                    truth.GetInputPort("contact_results"))

    # Each system's outputs at its own period, stamped when computed; the plant's state
    # and what is read from it (R_AG_FG, the truth) as current when logged.
    loggers = {}
    period = scenario.sensor.period
    for name, sensor in zip(SENSORS, sensors):
        for port in ("measured_forces", "displacements", "true_loads", "true_wrench", "G"):
            loggers[f"{name}.{port}"] = log_computed(builder, sensor.GetOutputPort(port),
                                                     period)
    for system, ports, system_period in (
            (fingers, ("fingertip_targets", "status", "mode", "slip_AG", "regrasps"),
             scenario.finger_controller.period),
            (arm, ("p_AG_FG_desired", "phase", "arm_command"), scenario.arm_trajectory.period),
            (classifier, ("stiffness_class",), scenario.stiffness.progress_time)):
        for port in ports:
            loggers[f"{system.get_name()}.{port}"] = log_computed(
                builder, system.GetOutputPort(port), system_period)
    loggers["arm_interface.R_AG_FG"] = log_as_read(builder, interface.GetOutputPort("R_AG_FG"),
                                                   period)
    loggers["plant.arm_state"] = log_as_read(builder, plant.get_state_output_port(station.arm),
                                             period)
    loggers["truth"] = log_as_read(builder, truth.GetOutputPort("truth"), TRUTH_LOG_PERIOD)
    systems = {"sensors": sensors, "stiffness_classifier": classifier,
               "finger_controller": fingers, "arm_trajectory": arm,
               "arm_interface": interface, "truth": truth}
    return station, systems, loggers


def initial_arm_positions(scenario):
    x1, x2 = scenario.finger_controller.initial_fingertip_x_FG
    return joint_targets(np.asarray(scenario.arm_trajectory.p_AG_initial), x1, -x2)


def simulate_grasp(diagram, station, loggers, scenario, progress=True, events=(),
                   q0=None, monitor=None):
    """Start the arm at q0 (default: its initial waypoint, fingers open), simulate
    (recording Meshcat when there is one) until duration_s or until `monitor` ends the
    run (runner.simulate_diagram), and return (signals, RunTiming)."""
    q0 = initial_arm_positions(scenario) if q0 is None else q0

    def setup(context):
        station.plant.SetPositions(station.plant.GetMyMutableContextFromRoot(context),
                                   station.arm, q0)

    visualizer = station.meshcat_visualizer
    if visualizer is not None:
        visualizer.StartRecording()
    simulator, timing = simulate_diagram(diagram, scenario, setup, progress, events=events,
                                         monitor=monitor)
    if visualizer is not None:
        visualizer.PublishRecording()
    return collect_signals(loggers, simulator.get_context()), timing


def run_grasp_diagram(name, scenario, meshcat=None, progress=True, extend=None, done=None):
    """Build the grasp loop as diagram `name` and simulate it; `extend(builder, station,
    loggers)`, when given, adds an experiment's own systems and loggers before the
    build and returns its simulation events ((time_s, action) pairs); `done(station,
    systems)`, when given, returns the Simulator monitor that ends the run once its work
    is done. Returns (signals, RunTiming)."""
    builder = DiagramBuilder()
    station, systems, loggers = add_grasp_systems(builder, scenario, meshcat)
    events = extend(builder, station, loggers) if extend is not None else ()
    diagram = builder.Build()
    diagram.set_name(name)
    monitor = done(station, systems) if done is not None else None
    return simulate_grasp(diagram, station, loggers, scenario, progress, events,
                          monitor=monitor)
