"""The transfer experiment of seed 000 (Figs. 9-10) and seed 001 (Fig. 10): the arm brings
the fingers to an object at an arbitrary position, the fingers grasp it by touch,
classify its stiffness, hold it against slip while the arm moves it, and release it when
the slippage direction in AG says it touched the ground. No controller reads the
ground's height or the object's position.

The diagram (every system named):
    arm_trajectory (25 ms) --p_AG_FG_desired--> arm_interface (25 ms, IK) --desired
    state--> plant;  finger_controller (25 ms) --fingertip_targets--> arm_interface;
    finger{1,2}_sensor (100 ms) --measured forces, displacements--> finger_controller,
    stiffness_classifier (100 ms);  handshake: arm_command <-> finger status.
"""

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from tactile_drake import arm_geometry as geo
from tactile_drake.analysis import transfer_figures, transfer_metrics
from tactile_drake.control.arm_interface import ArmInterface
from tactile_drake.control.arm_trajectory import ArmTrajectory
from tactile_drake.control.finger_controller import FingerController
from tactile_drake.control.stiffness import StiffnessClassifier
from tactile_drake.experiments.runner import simulate, timing_metrics
from tactile_drake.kinematics import joint_targets
from tactile_drake.scenario import Scenario
from tactile_drake.sensor.system import add_sensor
from tactile_drake.station import AddStation
from tactile_drake.truth_probe import TruthProbe

SENSORS = tuple(geo.sensor_frame_name(k) for k in geo.FINGER_NAMES)
CONTROL_LOG_PERIOD = 0.025


def default_scenario():
    return Scenario(duration_s=120.0)


def _log(builder, loggers, name, port, period):
    loggers[name] = LogVectorOutput(port, builder, period)


def build_transfer(scenario, meshcat=None):
    """The diagram, the station handles and the loggers (name -> VectorLogSink)."""
    builder = DiagramBuilder()
    station = AddStation(builder, scenario, meshcat)
    plant = station.plant
    sensors = [add_sensor(builder, station, name, scenario.sensor,
                          seed=scenario.random_seed * 2 + k)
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
    builder.Connect(fingers.GetOutputPort("status"), arm.GetInputPort("finger_status"))
    builder.Connect(arm.GetOutputPort("p_AG_FG_desired"),
                    interface.GetInputPort("p_AG_FG_desired"))
    builder.Connect(fingers.GetOutputPort("fingertip_targets"),
                    interface.GetInputPort("fingertip_targets"))
    builder.Connect(plant.get_state_output_port(station.arm),
                    interface.GetInputPort("arm_state"))
    for name in ("R_AG_FG", "finger_joint_angles"):
        builder.Connect(interface.GetOutputPort(name), fingers.GetInputPort(name))
    builder.Connect(interface.GetOutputPort("desired_state"),
                    plant.get_desired_state_input_port(station.arm))
    truth = builder.AddNamedSystem("truth", TruthProbe(station))
    builder.Connect(plant.get_body_poses_output_port(), truth.GetInputPort("body_poses"))
    builder.Connect(plant.get_contact_results_output_port(),
                    truth.GetInputPort("contact_results"))

    loggers = {}
    period = scenario.sensor.period
    for name, sensor in zip(SENSORS, sensors):
        for port in ("measured_forces", "displacements", "true_loads", "true_wrench", "G"):
            _log(builder, loggers, f"{name}.{port}", sensor.GetOutputPort(port), period)
    for port in ("fingertip_targets", "status", "mode", "slip_AG"):
        _log(builder, loggers, f"finger_controller.{port}", fingers.GetOutputPort(port),
             CONTROL_LOG_PERIOD)
    for port in ("p_AG_FG_desired", "phase", "arm_command"):
        _log(builder, loggers, f"arm_trajectory.{port}", arm.GetOutputPort(port),
             CONTROL_LOG_PERIOD)
    _log(builder, loggers, "stiffness_classifier.stiffness_class",
         classifier.GetOutputPort("stiffness_class"), period)
    _log(builder, loggers, "arm_interface.R_AG_FG", interface.GetOutputPort("R_AG_FG"),
         period)
    _log(builder, loggers, "plant.arm_state", plant.get_state_output_port(station.arm),
         period)
    _log(builder, loggers, "truth", truth.GetOutputPort("truth"), CONTROL_LOG_PERIOD)
    diagram = builder.Build()
    diagram.set_name("transfer")
    return diagram, station, loggers


def initial_arm_positions(scenario):
    x1, x2 = scenario.finger_controller.initial_fingertip_x_FG
    return joint_targets(np.asarray(scenario.arm_trajectory.p_AG_initial), x1, -x2)


def collect_signals(loggers, context):
    signals = {}
    for name, logger in loggers.items():
        log = logger.FindLog(context)
        signals[name] = log.data().T
        signals[name + ".t"] = log.sample_times()
    return signals


def run(scenario, meshcat=None, progress=True):
    """Simulate the transfer. Returns (signals, metrics, make_figures)."""
    diagram, station, loggers = build_transfer(scenario, meshcat)
    q0 = initial_arm_positions(scenario)

    def setup(context):
        station.plant.SetPositions(station.plant.GetMyMutableContextFromRoot(context),
                                   station.arm, q0)

    if station.meshcat_visualizer is not None:
        station.meshcat_visualizer.StartRecording()
    simulator, wall = simulate(diagram, scenario, setup, progress)
    if station.meshcat_visualizer is not None:
        station.meshcat_visualizer.PublishRecording()
    signals = collect_signals(loggers, simulator.get_context())
    metrics = {"experiment": "transfer", "object": scenario.scene.object,
               **transfer_metrics.compute(signals, scenario),
               **timing_metrics(scenario, wall)}
    return signals, metrics, lambda d: transfer_figures.plot(signals, scenario, d)
