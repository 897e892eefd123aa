import numpy as np
import pytest
from pydrake.multibody.parsing import AddDirectives, ModelDirective
from pydrake.systems.analysis import Simulator

from tactile_drake.arm import geometry as geo
from tactile_drake.station.contact_summary import dome_contact_summary
from tactile_drake.errors import ScenarioError
from tactile_drake.arm.kinematics import joint_targets
from tactile_drake.station.objects import OBJECTS
from tactile_drake.station.builder import MakeStation, hydroelastic_geometry_names
from tactile_drake.station.config import StationConfig, press_rig_config

MOVING_RIG_BODIES = ("rig_carriage_z", "rig_dome")  # those that ride the z joint


def _press(object_name, force_N, duration=0.8):
    """Press the rig's dome down on the object with a constant joint force; return the
    contact summary on the dome and the total downward load (command + rig weight)."""
    diagram, station = MakeStation(press_rig_config(object_name))
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    diagram.GetInputPort("press_rig.actuation").FixValue(context, [0, 0, -force_N, 0])
    simulator.AdvanceTo(duration)
    plant = station.plant
    plant_context = plant.GetMyContextFromRoot(context)
    results = plant.get_contact_results_output_port().Eval(plant_context)
    weight = 9.81 * sum(plant.GetBodyByName(n).default_mass() for n in MOVING_RIG_BODIES)
    return dome_contact_summary(results, station.dome_geometry_ids["rig_sensor"]), \
        force_N + weight


@pytest.mark.parametrize("object_name", sorted(OBJECTS))
@pytest.mark.parametrize("force_N", [0.3, 1.5])
def test_fingertip_contact_is_hydroelastic_and_matches_the_press(object_name, force_N):
    summary, load = _press(object_name, force_N)
    f_W, faces, point_contacts = summary[:3], summary[3], summary[4]
    assert point_contacts == 0, "silent fallback to point contact"
    assert faces > 0
    assert abs(f_W[2] - load) <= 0.05 * load
    assert np.linalg.norm(f_W[:2]) < 1e-2 * load


def test_every_collision_geometry_is_hydroelastic():
    _, station = MakeStation(StationConfig())
    kinds = hydroelastic_geometry_names(station.scene_graph)
    assert set(kinds) >= {"arm::finger1_link3/dome", "arm::finger2_link3/dome",
                          "paper_box::body/collision", "floor::body/collision"}
    assert all("hydroelastic" in kind for kind in kinds.values())
    assert "compliant" in kinds["arm::finger1_link3/dome"]


def test_object_rests_on_the_floor_at_its_ag_position():
    config = StationConfig()
    config.scene.object = "wood_block"
    config.scene.object_position_mm = [240.0, -190.0]
    diagram, station = MakeStation(config)
    context = diagram.CreateDefaultContext()
    plant = station.plant
    X_AG_O = plant.CalcRelativeTransform(plant.GetMyContextFromRoot(context),
                                         plant.GetFrameByName("AG"),
                                         station.object_body.body_frame())
    # Shoulder 240 mm above the floor, block centre 20 mm above it.
    assert np.allclose(X_AG_O.translation(), [0.22, 0.24, -0.19], atol=1e-9)


def test_station_exports_dotted_ports():
    diagram, _ = MakeStation(StationConfig())
    assert diagram.HasInputPort("arm.desired_state")
    for name in ("plant.state", "plant.contact_results", "plant.body_poses"):
        assert diagram.HasOutputPort(name)


def test_the_station_takes_a_station_config_and_checks_it_first():
    from tactile_drake.experiments.scenario import Scenario
    with pytest.raises(TypeError, match="takes a StationConfig"):
        MakeStation(Scenario())
    config = StationConfig()
    config.fingertip.friction = 0.0
    with pytest.raises(ScenarioError,
                       match=r"'fingertip.friction' must be a number within \(0, 3\]"):
        MakeStation(config)
    config = StationConfig()
    config.plant_config.contact_model = "point"
    with pytest.raises(ScenarioError, match="'plant_config.contact_model' must be one of"):
        MakeStation(config)


def test_missing_model_file_is_named():
    config = StationConfig(directives=[ModelDirective(add_directives=AddDirectives(
        file="package://tactile_drake/scenes/no_such_scene.dmd.yaml"))])
    with pytest.raises(ScenarioError, match="no_such_scene"):
        MakeStation(config)


@pytest.mark.parametrize("object_name", ["paper_box", "wood_block", "aluminium_block",
                                         "paper_cup"])
def test_objects_rest_on_the_floor_without_drifting(object_name):
    assert _floor_drift(object_name) < 0.6e-3  # settling into its penetration, no walking


def test_without_the_margin_the_aluminium_block_walks_on_the_floor_at_the_stations_step():
    """Drake's flat-on-flat instability at 25 ms steps (5.8 mm in 5 s; 0.6 um with the
    margin): what the margin is there for."""
    assert _floor_drift("aluminium_block", margin_mm=0.0) > 1e-3


def _floor_drift(object_name, margin_mm=None):
    """The largest distance (m) the object moves from where it starts over 5 s on the
    floor at the station's default plant step, the arm well clear."""
    config = StationConfig()
    config.scene.object = object_name
    if margin_mm is not None:
        config.scene.object_hydroelastic_margin_mm = margin_mm
    diagram, station = MakeStation(config)
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    q = joint_targets(np.array([0.18, 0.25, -0.1]), 0.035, 0.035)  # arm well clear
    diagram.GetInputPort("arm.desired_state").FixValue(context, np.concatenate([q, 0 * q]))
    plant = station.plant
    plant_context = plant.GetMyContextFromRoot(context)
    plant.SetPositions(plant.GetMyMutableContextFromRoot(context), station.arm, q)
    p0 = plant.EvalBodyPoseInWorld(plant_context, station.object_body).translation().copy()
    drift = 0.0
    for t in np.arange(0.5, 5.01, 0.5):
        simulator.AdvanceTo(t)
        p = plant.EvalBodyPoseInWorld(plant_context, station.object_body).translation()
        drift = max(drift, np.linalg.norm(p - p0))
    return drift


@pytest.mark.parametrize("object_name, margin", [("paper_cup", 1e-3), ("sinusoid_object", None)])
def test_a_free_object_gets_the_hydroelastic_margin_a_welded_one_not(object_name, margin):
    config = StationConfig()
    config.scene.object = object_name
    _, station = MakeStation(config)
    inspector = station.scene_graph.model_inspector()
    for gid in station.plant.GetCollisionGeometriesForBody(station.object_body):
        props = inspector.GetProximityProperties(gid)
        assert (props.GetPropertyOrDefault("hydroelastic", "margin", None)) == margin


def test_finger_joints_carry_their_drives_reflected_inertia():
    """rho^2 I_rotor on every finger joint (the geared micro motors), none on the arm's:
    it is what keeps the contact solver from seeing a fingertip of a few grams."""
    _, station = MakeStation(StationConfig())
    plant = station.plant
    context = plant.CreateDefaultContext()
    reflected = geo.FINGER_GEAR_RATIO ** 2 * geo.FINGER_ROTOR_INERTIA
    assert reflected == pytest.approx(1e-4)
    for name in geo.ALL_JOINTS:
        actuator = plant.GetJointActuatorByName(name)
        expected = reflected if name.startswith("finger") else 0.0
        assert actuator.calc_reflected_inertia(context) == pytest.approx(expected), name


def test_the_object_mass_scale_scales_mass_and_inertia():
    config = StationConfig()
    config.scene.object = "wood_block"
    config.scene.object_mass_scale = 2.5
    diagram, station = MakeStation(config)
    context = station.plant.GetMyContextFromRoot(diagram.CreateDefaultContext())
    spec = OBJECTS["wood_block"]
    assert station.object_body.default_mass() == pytest.approx(2.5 * spec.mass_kg)
    inertia = station.object_body.CalcSpatialInertiaInBodyFrame(context)
    assert inertia.CalcRotationalInertia().CopyToFullMatrix3()[0, 0] == pytest.approx(
        2.5 * 1.01e-5)


@pytest.mark.parametrize("scale,message", [(0.0, r"within \[0.1, 10\]"),
                                           (float("nan"), r"within \[0.1, 10\]")])
def test_a_bad_mass_scale_is_refused(scale, message):
    config = StationConfig()
    config.scene.object_mass_scale = scale
    with pytest.raises(ScenarioError, match="scene.object_mass_scale"):
        config.validate()
