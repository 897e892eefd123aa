"""The transfer experiment end to end (seed 000 Figs. 9-10): runs of both objects through
the CLI's own code path, each ending by itself once the object is released and still; the
monitor that ends it; and the controller's blindness to the ground height and the
object's position (slow: `python -m pytest -m slow`)."""

import json

import numpy as np
import pytest
from pydrake.multibody.math import SpatialVelocity
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus

from tactile_drake.app.cli import main
from tactile_drake.control.arm_trajectory import ArmPhase, ArmTrajectoryState
from tactile_drake.experiments import transfer
from tactile_drake.experiments.grasp_loop import add_grasp_systems, initial_arm_positions
from tactile_drake.experiments.runner import collect_signals
from tactile_drake.experiments.scenario import load_scenario

F2 = 1.8


def _run(tmp_path_factory, *overrides):
    out = tmp_path_factory.mktemp("transfer") / "run"
    assert main(["run", "transfer", "--out", str(out), "--quiet",
                 *sum((["--set", o] for o in overrides), [])]) == 0
    return json.loads((out / "metrics.json").read_text()), out


@pytest.fixture(scope="module", params=["paper_box", "wood_block"])
def transfer_run(request, tmp_path_factory):
    return request.param, *_run(tmp_path_factory, f"scene.object={request.param}")


def _assert_successful(metrics):
    assert metrics["lifted"] and not metrics["dropped"]
    assert metrics["released_on_ground"]
    assert max(metrics["peak_total_normal_force_N"]) <= F2
    assert 0.0 <= metrics["release_delay_s"] <= 1.0
    assert metrics["success"]


def test_transfer_succeeds(transfer_run):
    _, metrics, _ = transfer_run
    _assert_successful(metrics)


def test_F2_bounds_the_normal_part_the_sensor_reads_not_the_friction_beside_it(
        transfer_run):
    _, metrics, _ = transfer_run
    normal, whole = metrics["peak_total_normal_force_N"], metrics["peak_contact_force_N"]
    measured = metrics["peak_measured_total_normal_force_N"]
    for k in range(2):
        # The friction carrying the weight makes the whole force larger; the sensor's
        # sum of element normals reads the normal part within a few per cent.
        assert normal[k] < whole[k]
        assert measured[k] == pytest.approx(normal[k], rel=0.06)


def test_stiffness_class_and_slip_signs(transfer_run):
    name, metrics, _ = transfer_run
    assert metrics["stiffness_class"] == {"paper_box": "soft", "wood_block": "hard"}[name]
    # Fig. 9-10: slip toward +x_AG while lifting, -x_AG first at ground contact.
    assert metrics["first_slip_sign_x_AG_while_lifting"] == 1
    assert metrics["first_slip_sign_x_AG_at_ground_contact"] == -1


def test_run_directory_is_complete(transfer_run):
    _, metrics, out = transfer_run
    assert {p.name for p in (out / "figures").iterdir()} == {
        "slip_and_fingertip_x_AG.png", "normal_forces.png"}
    signals = np.load(out / "signals.npz")
    for name in ("finger1_sensor.measured_forces", "finger1_sensor.true_loads", "truth"):
        assert signals[name].shape[0] == signals[name + ".t"].shape[0] > 0
    # Done by itself well before the cap (300 s; carry_lift adds ~40 s to the papers' run).
    assert metrics["ended_by"] == "done" and metrics["sim_time_s"] < 170.0
    assert metrics["real_time_factor"] > 0


@pytest.mark.slow
@pytest.mark.parametrize("overrides", [
    ("scene.place_surface_height_mm=30",), ("scene.place_surface_height_mm=10",),
    ("scene.object_position_mm=[260, -200]",), ("scene.object_position_mm=[240, -200]",)])
def test_blind_to_ground_height_and_object_position(tmp_path_factory, overrides):
    metrics, _ = _run(tmp_path_factory, *overrides)
    _assert_successful(metrics)


@pytest.mark.slow
@pytest.mark.parametrize("setting", ["release=force_drop", "release=known_height",
                                     "grip=fixed"])
def test_each_baseline_transfers_the_paper_box_in_the_nominal_scene(tmp_path_factory,
                                                                   setting):
    metrics, _ = _run(tmp_path_factory, f"finger_controller.{setting}")
    _assert_successful(metrics)
    if setting == "grip=fixed":  # no classification; squeezed to the firm 1.2 N, not F1
        assert metrics["stiffness_class"] == "unclassified"
        assert min(metrics["peak_measured_total_normal_force_N"]) > 1.1


@pytest.mark.slow
def test_known_height_releases_in_the_air_when_the_table_is_not_where_it_believes(
        tmp_path_factory):
    """No table (the floor, 20 mm lower than believed): it lets go 20 mm up."""
    metrics, _ = _run(tmp_path_factory, "finger_controller.release=known_height",
                      "scene.place_surface_height_mm=0")
    assert metrics["release_time_s"] < metrics["ground_contact_time_s"]
    assert not metrics["success"]


@pytest.mark.parametrize("overrides, message", [
    (["finger_controller.soft_target_force=1.9"], "exceeds max_force F2"),
    (["arm_trajectory.p_AG_C=[0.7, 0.25, -0.1]"], "out of the arm's reach"),
    (["scene.object=teapot"], "'scene.object' must be a catalogue name"),
])
def test_bad_settings_fail_before_simulating(tmp_path, capsys, overrides, message):
    out = tmp_path / "run"
    assert main(["run", "transfer", "--out", str(out), "--quiet",
                 *sum((["--set", o] for o in overrides), [])]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_default_scenario_is_the_papers():
    scenario = load_scenario(defaults=transfer.default_scenario())
    assert scenario.sensor.period == 0.1
    assert scenario.finger_controller.period == scenario.arm_trajectory.period == 0.025


def _monitor_at_done(speed_m_per_s, phase=ArmPhase.DONE):
    """The transfer's done monitor on a built diagram whose arm is in `phase`, the object
    moving at speed_m_per_s along x_W; (monitor, context)."""
    builder = DiagramBuilder()
    station, systems, _ = add_grasp_systems(builder, transfer.default_scenario())
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    arm = systems["arm_trajectory"]
    arm.set_step_state(arm.GetMyMutableContextFromRoot(context),
                       ArmTrajectoryState(phase, np.zeros(3)))
    plant = station.plant
    plant.SetFreeBodySpatialVelocity(
        plant.GetMyMutableContextFromRoot(context), station.object_body,
        SpatialVelocity(np.zeros(3), [speed_m_per_s, 0, 0]))
    return transfer.done_monitor(station, systems), context


def _statuses(monitor, context, times):
    statuses = []
    for t in times:
        context.SetTime(t)
        statuses.append(monitor(context).severity())
    return statuses


@pytest.mark.parametrize("phase", [ArmPhase.DONE, ArmPhase.HALTED])
def test_the_run_ends_once_the_arm_is_done_or_halted_and_the_object_still_for_a_second(
        phase):
    # HALTED is final too: an emergency stop, a blocked carry, a too heavy object let go
    # or a lost grip would otherwise run to the duration cap.
    monitor, context = _monitor_at_done(0.0, phase)
    nothing, ended = EventStatus.Severity.kDidNothing, EventStatus.Severity.kReachedTermination
    assert _statuses(monitor, context, [10.0, 10.5, 10.975, 11.0]) == [nothing] * 3 + [ended]


@pytest.mark.parametrize("speed, phase", [
    (1e-3, ArmPhase.DONE), (1e-3, ArmPhase.HALTED), (0.0, ArmPhase.MOVE6),
    (0.0, ArmPhase.SET_DOWN), (0.0, ArmPhase.CARRY)])
def test_the_run_goes_on_while_the_object_moves_or_the_arm_is_not_done(speed, phase):
    monitor, context = _monitor_at_done(speed, phase)
    assert set(_statuses(monitor, context, [10.0, 11.0, 12.0])) == {
        EventStatus.Severity.kDidNothing}


PAPER = ("preset=paper",)


@pytest.mark.slow
def test_the_default_keeps_the_true_force_within_F2_where_the_papers_pass_it(
        tmp_path_factory):
    """A drawn object (object-generalization, seed 5151, trial 126: a 130 g box, 29 mm
    across, E 4.4e6 Pa): the papers' rules, acting on the 100 ms-old measured force,
    reach a true normal force of 2.04 N; the default stays within F2 (1.39 N). (The
    catalogue's wood block at yaw 10 deg passed F2 only by the whole force |f|, 1.88 N;
    its normal part is 1.73 N.)"""
    scene = ("duration_s=280", "finger_controller.initial_fingertip_x_FG=[0.055, -0.055]",
             "arm_trajectory.p_AG_initial=[0.15, 0.25, -0.1]", "random_seed=913079",
             "scene.object=box", "scene.object_friction=0.6607395665003577",
             "scene.object_height_mm=30.986611416114176",
             "scene.object_hydroelastic_modulus=4368604.915638171",
             "scene.object_mass_kg=0.13046977413885102",
             "scene.object_position_mm[0]=245.86685595457263",
             "scene.object_position_mm[1]=-202.27707739390615",
             "scene.object_width_mm=28.980436371506727",
             "scene.object_yaw_deg=-1.7685250921946203",
             "scene.place_surface_height_mm=42.967436908535355")
    paper, _ = _run(tmp_path_factory, *scene, *PAPER)
    robust, _ = _run(tmp_path_factory, *scene)
    assert max(paper["peak_total_normal_force_N"]) > F2 and not paper["success"]
    _assert_successful(robust)


@pytest.mark.slow
def test_a_grasp_off_the_centre_of_mass_is_felt_and_grasped_again_nearer_it(
        tmp_path_factory):
    """The wood block 8 mm off the grasp point along z_AG: with the papers' rules it turns
    in the pinch and slides; the default reads the offset, sets it down and re-grasps.
    (Since the free objects' 1 mm hydroelastic margin, 0439ecb, a second re-grasp follows
    the block where the set-down left it, and the last grasp creeps ~1 mm over the 40 s
    carry: held, against the papers' turning slide past 5 mm.)"""
    scene = ("scene.object=wood_block", "scene.object_position_mm=[250, -192]")
    paper, _ = _run(tmp_path_factory, *scene, *PAPER)
    robust, _ = _run(tmp_path_factory, *scene)
    assert not paper["success"] and paper["max_slip_while_held_mm"] > 5.0
    assert paper["regrasps"] == 0
    _assert_successful(robust)
    assert robust["regrasps"] >= 1 and robust["max_slip_while_held_mm"] < 2.0


@pytest.mark.slow
def test_a_carry_that_meets_a_high_table_is_blocked_not_dragged(tmp_path_factory):
    """A 45 mm table is higher than Table 1's carry clears: the carry_contact stop rule
    (the default raise goes over it) halts the arm with the box held. On one sample of
    contact: the default's two (carry_contact_samples, b92ec2c) miss it, below."""
    metrics, out = _run(tmp_path_factory, "scene.object=paper_box",
                        "scene.place_surface_height_mm=45", "arm_trajectory.carry_lift=0",
                        "finger_controller.carry_contact=stop",
                        "finger_controller.carry_contact_samples=1")
    assert metrics["carry_contact_time_s"] is not None
    assert metrics["release_time_s"] is None and not metrics["success"]
    assert max(metrics["peak_total_normal_force_N"]) <= F2
    assert metrics["max_slip_while_held_mm"] < 1.0  # not dragged through the grip


@pytest.mark.slow
def test_the_default_carry_goes_over_a_45_mm_table_untouched(tmp_path_factory):
    """carry_lift: the box's foot passes 70 mm above its floor, over the 45 mm table."""
    metrics, _ = _run(tmp_path_factory, "scene.object=paper_box",
                      "scene.place_surface_height_mm=45")
    assert metrics["success"] and metrics["carry_raises"] == 0
    assert metrics["max_slip_while_held_mm"] < 1.0  # not dragged through the grip


@pytest.mark.slow
def test_the_default_carry_over_a_higher_table_is_raised_not_dragged(tmp_path_factory):
    """An 80 mm table, above the lifted carry: met, backed off from, carried over. (On
    Table 1's carry a 45 mm table's edge showed on one relaxed sample only, which
    carry_contact_samples=2 missed: the box was dragged 7 mm up it.)"""
    metrics, _ = _run(tmp_path_factory, "scene.object=paper_box",
                      "scene.place_surface_height_mm=80")
    assert metrics["carry_raises"] >= 1
    assert metrics["max_slip_while_held_mm"] < 1.0  # not dragged through the grip


@pytest.mark.slow
def test_an_emergency_stop_says_which_force_stopped_it(tmp_path_factory):
    """The papers' F2 stop, provoked by an F2 of 0.2 N, passed while the fingers still
    close at v0 on the wood block (classifying it): the metrics give the measured forces
    it acted on. (With F2 = 0.3 N, at 25 ms plant steps, the grasp reached its 0.3 N
    target on the same sample and stopped closing first: no stop.) The adaptive grip's
    forces and the predicted limit's margin, unused by the papers' rules, are scaled
    with F2 so that the config stays valid."""
    metrics, _ = _run(tmp_path_factory, "scene.object=wood_block", *PAPER, *(
        f"finger_controller.{name}={value}" for name, value in (
            ("max_force", 0.2), ("soft_target_force", 0.15), ("firm_target_force", 0.2),
            ("hold_max_force", 0.2), ("fixed_grip_force", 0.2),
            ("adaptive_grasp_force", 0.1), ("grip_force_cap", 0.2),
            ("force_limit_margin", 0.02))))
    assert metrics["emergency_stop_time_s"] is not None
    assert max(metrics["emergency_stop_measured_force_N"]) >= 0.2


def _transfer_simulators(scenario, shifts_z_AG):
    """One wood-block transfer diagram and a Simulator of it per shift: each starts as the
    transfer does, the block moved by that much along z_AG (m) in its own context."""
    builder = DiagramBuilder()
    station, _, loggers = add_grasp_systems(builder, scenario)
    diagram = builder.Build()
    plant, simulators = station.plant, []
    for shift in shifts_z_AG:
        simulator = Simulator(diagram)
        ApplySimulatorConfig(scenario.simulator_config, simulator)
        plant_context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
        plant.SetPositions(plant_context, station.arm, initial_arm_positions(scenario))
        X_WO = plant.GetFreeBodyPose(plant_context, station.object_body)
        X_WO.set_translation(X_WO.translation()
                             + station.X_W_AG.rotation() @ [0.0, 0.0, shift])
        plant.SetFreeBodyPose(plant_context, station.object_body, X_WO)
        simulator.Initialize()
        simulators.append(simulator)
    return simulators, loggers


@pytest.mark.slow
def test_simulators_of_one_diagram_advanced_in_turn_each_give_what_they_give_alone():
    # The caches the controllers keep on their Systems are facts of their pure steps:
    # another context advanced in between changes no signal.
    scenario = load_scenario(overrides=["scene.object=wood_block"],
                             defaults=transfer.default_scenario())
    shifts, chunk = (0.0, 0.006), 0.07  # chunks end between the controllers' ticks
    alone = []
    for shift in shifts:
        (simulator,), loggers = _transfer_simulators(scenario, [shift])
        simulator.AdvanceTo(scenario.duration_s)
        alone.append(collect_signals(loggers, simulator.get_context()))
    simulators, loggers = _transfer_simulators(scenario, shifts)
    for t in np.arange(chunk, scenario.duration_s + chunk, chunk):
        for simulator in simulators:
            simulator.AdvanceTo(min(t, scenario.duration_s))
    for reference, simulator in zip(alone, simulators):
        signals = collect_signals(loggers, simulator.get_context())
        assert sorted(signals) == sorted(reference)
        assert [name for name in signals
                if signals[name].tobytes() != reference[name].tobytes()] == []
    assert not np.array_equal(alone[0]["finger_controller.mode"],
                              alone[1]["finger_controller.mode"])


def test_metrics_read_the_arm_and_the_fingers_each_on_their_own_ticks(tmp_path):
    # The arm planner at 1 ms, the finger controller at 25 ms: their logs differ in
    # length (the property test's example: a broadcast error in the metrics).
    main(["run", "transfer", "--out", str(tmp_path / "run"), "--quiet",
          "--set", "arm_trajectory.period=0.001", "--set", "duration_s=0.5"])
    metrics = json.loads((tmp_path / "run" / "metrics.json").read_text())
    assert metrics["sim_time_s"] == pytest.approx(0.5) and not metrics["success"]
