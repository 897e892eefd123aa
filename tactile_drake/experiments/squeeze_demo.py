"""A scripted squeeze-lift-release of the scenario's object with the station alone: no
sensor, no tactile control, joint targets from IK at a few knots played by Drake's own
TrajectorySource (so no Python runs at the plant's step rate). It is the station's smoke
test and the benchmark's workload."""

import dataclasses as dc

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from tactile_drake.arm import geometry as geo
from tactile_drake.station.contact_summary import SUMMARY_SIZE, ContactSummary
from tactile_drake.experiments.runner import (collect_signals, log_as_read, log_computed,
                                              simulate_diagram)
from tactile_drake.experiments.scenario import Scenario, graspable_object_spec
from tactile_drake.arm.kinematics import joint_targets
from tactile_drake.station.objects import object_spec
from tactile_drake.sensor.system import add_sensor
from tactile_drake.station.builder import AddStation
from tactile_drake.experiments.run_directory import save_figure


def default_scenario():
    return Scenario(duration_s=10.0)


def check_scenario(scenario):
    """Raise ScenarioError for settings that only the whole scenario shows wrong."""
    graspable_object_spec(scenario, "demo")


@dc.dataclass(frozen=True)
class SqueezePlan:
    """Times in s, positions in mm in AG (Table 1 of seed 000)."""
    grasp_point_mm: tuple = (220.0, 250.0, -200.0)
    lift_mm: float = 35.0
    open_clearance_mm: float = 5.0  # dome surface to object face, fingers open
    squeeze_mm: float = 2.0  # targets this far inside the object's faces
    close_s: float = 1.0
    closed_s: float = 2.5
    lifted_s: float = 5.0
    hold_s: float = 6.0
    lowered_s: float = 8.5
    opened_s: float = 9.5


def squeeze_trajectory(scenario, plan=SqueezePlan()):
    """Joint-target trajectory [q (11)] through the plan's knots."""
    half = object_spec(scenario.scene).half_width + geo.DOME_RADIUS
    open_w = half + plan.open_clearance_mm * 1e-3
    closed_w = half - plan.squeeze_mm * 1e-3
    p_grasp = np.asarray(plan.grasp_point_mm) * 1e-3
    p_lift = p_grasp - np.array([plan.lift_mm * 1e-3, 0.0, 0.0])  # up is -x_AG
    knots = [(0.0, p_grasp, open_w), (plan.close_s, p_grasp, open_w),
             (plan.closed_s, p_grasp, closed_w), (plan.lifted_s, p_lift, closed_w),
             (plan.hold_s, p_lift, closed_w), (plan.lowered_s, p_grasp, closed_w),
             (plan.opened_s, p_grasp, open_w)]
    times = [t for t, _, _ in knots]
    q = np.column_stack([joint_targets(p, w, w) for _, p, w in knots])
    return PiecewisePolynomial.FirstOrderHold(times, q)


def build_squeeze_demo(scenario, meshcat=None, log_period=0.01, with_sensors=False):
    """Diagram, station handles, and the loggers {'object_state', 'contact'};
    `with_sensors` adds both fingertips' optical tactile sensors (for the benchmark) and
    logs their true wrench ('<sensor>.true_wrench')."""
    builder = DiagramBuilder()
    station = AddStation(builder, scenario.station_config(), meshcat)
    sensors = ([add_sensor(builder, station, name, scenario.sensor)
                for name in geo.SENSOR_NAMES] if with_sensors else [])
    plant = station.plant
    traj = squeeze_trajectory(scenario)
    source = builder.AddNamedSystem("joint_targets",
                                    TrajectorySource(traj, output_derivative_order=1))
    builder.Connect(source.get_output_port(),
                    plant.get_desired_state_input_port(station.arm))
    summary = builder.AddNamedSystem("contact_summary",
                                     ContactSummary(station.dome_geometry_ids.values()))
    builder.Connect(plant.get_contact_results_output_port(), summary.get_input_port())
    loggers = {
        "object_state": log_as_read(builder,
                                    plant.get_state_output_port(station.object_instance),
                                    log_period),
        "contact": log_as_read(builder, summary.get_output_port(), log_period),
        **{f"{sensor.get_name()}.true_wrench": log_computed(
            builder, sensor.GetOutputPort("true_wrench"), scenario.sensor.period)
           for sensor in sensors},
    }
    diagram = builder.Build()
    diagram.set_name("squeeze_demo")
    return diagram, station, loggers, traj


def set_initial_arm_state(diagram, station, context, q_arm):
    """Start the arm at its first joint target, at rest."""
    plant_context = station.plant.GetMyMutableContextFromRoot(context)
    station.plant.SetPositions(plant_context, station.arm, q_arm)


def summarize(scenario, loggers, context):
    """The demo's metrics straight from the loggers of a finished simulation."""
    return analyze(collect_signals(loggers, context), scenario)


def simulate(scenario, meshcat=None, progress=True):
    """Simulate the demo. Returns (signals, RunTiming)."""
    diagram, station, loggers, traj = build_squeeze_demo(scenario, meshcat)

    def setup(context):
        set_initial_arm_state(diagram, station, context, traj.value(0.0)[:, 0])

    if station.meshcat_visualizer is not None:
        station.meshcat_visualizer.StartRecording()
    simulator, timing = simulate_diagram(diagram, scenario, setup, progress)
    if station.meshcat_visualizer is not None:
        station.meshcat_visualizer.PublishRecording()
    return collect_signals(loggers, simulator.get_context()), timing


def analyze(signals, scenario):
    """The demo's metrics from the logged signals alone."""
    z = signals["object_state"][:, 6]  # free body: quaternion (4), position (3), ...
    per_dome = signals["contact"].reshape(len(z), -1, SUMMARY_SIZE)
    force = np.linalg.norm(per_dome[:, :, :3], axis=2)
    return {
        "object_lift_mm": float((z.max() - z[0]) * 1e3),
        "object_final_height_change_mm": float((z[-1] - z[0]) * 1e3),
        "peak_fingertip_force_N": [float(f) for f in force.max(axis=0)],
        "max_hydroelastic_faces_per_fingertip": [int(n) for n in per_dome[:, :, 3].max(axis=0)],
        "max_point_contacts_per_fingertip": [int(n) for n in per_dome[:, :, 4].max(axis=0)],
    }


def plot_demo(signals, scenario, figures_dir):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = signals["object_state.t"]
    z_mm = (signals["object_state"][:, 6] - signals["object_state"][0, 6]) * 1e3
    contact = signals["contact"]
    fig, (ax0, ax1) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
    ax0.plot(t, z_mm)
    ax0.set_ylabel("object height change [mm]")
    for k in range(contact.shape[1] // SUMMARY_SIZE):
        f = np.linalg.norm(contact[:, k * SUMMARY_SIZE:k * SUMMARY_SIZE + 3], axis=1)
        ax1.plot(signals["contact.t"], f, label=f"fingertip {k + 1}")
    ax1.set_ylabel("contact force on dome [N]")
    ax1.set_xlabel("time [s]")
    ax1.legend()
    fig.suptitle("Scripted squeeze-lift-release (station only)")
    fig.tight_layout()
    save_figure(fig, figures_dir / "squeeze_demo.png")
    plt.close(fig)
