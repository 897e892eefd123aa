"""Objects from outside the catalogue, through the scenario, the station and the command
line: a user's SDF or URDF file, a package:// URL, a parametric box or cylinder; the
checks each makes before anything is built; and a user's own cylinder transferred from
the command line and re-analysed (one 120 s transfer, ~13 s)."""

import json

import numpy as np
import pytest

from tactile_drake.analysis.run_data import load_run
from tactile_drake.app.cli import main
from tactile_drake.errors import ScenarioError
from tactile_drake.experiments import transfer, weight_change
from tactile_drake.experiments.scenario import dump_scenario, load_scenario
from tactile_drake.station.builder import MakeStation

from test_objects import write_sdf


def _object_pose_in_AG(station_config):
    diagram, station = MakeStation(station_config)
    plant = station.plant
    context = plant.GetMyContextFromRoot(diagram.CreateDefaultContext())
    X_AG_O = plant.CalcRelativeTransform(context, plant.GetFrameByName("AG"),
                                         station.object_body.body_frame())
    return X_AG_O, station


def test_a_relative_file_is_made_absolute_so_the_run_directory_names_it(tmp_path,
                                                                        monkeypatch):
    write_sdf(tmp_path)
    monkeypatch.chdir(tmp_path)
    scenario = load_scenario(overrides=["scene.object=cup.sdf"])
    assert scenario.scene.object == str(tmp_path / "cup.sdf")
    assert f"object: {tmp_path / 'cup.sdf'}" in dump_scenario(scenario)


@pytest.mark.parametrize("overrides, message", [
    (["scene.object=teapot"], r"^'scene.object' must be a catalogue name"),
    (["scene.object=box", "scene.object_mass_kg=0"], r"^'scene.object_mass_kg' must be"),
    (["scene.object=cylinder", "scene.object_width_mm=-3"], r"^'scene.object_width_mm'"),
    (["scene.object_stiffness=squishy"], r"^'scene.object_stiffness' must be one of"),
    (["scene.object=missing.urdf"], r"^'scene.object' \(.*missing.urdf'\): no such file"),
])
def test_bad_objects_stop_before_anything_is_built(overrides, message):
    with pytest.raises(ScenarioError, match=message):
        load_scenario(overrides=overrides)


def test_an_empty_value_on_the_command_line_is_the_empty_string():
    assert load_scenario(overrides=["scene.object="]).scene.object == ""


@pytest.mark.parametrize("overrides, message", [
    # 75 mm across: its faces at +-37.5 mm, the open domes' at +-35 mm.
    (["scene.object=box", "scene.object_width_mm=75"],
     r"^'scene.object_width_mm': the object spans -37.5 to \+37.5 mm .* at -35.0 to "
     r"\+35.0 mm"),
    # 40 mm turned 15 deg and 12 mm off the grasping point: 12 + 24.5 > 35.
    (["scene.object=wood_block", "scene.object_yaw_deg=15",
      "scene.object_position_mm=[262, -200]"], r"^'scene.object': the object spans"),
    ([], r"^'scene.object' must name the object the fingers grasp in the transfer"),
])
def test_the_transfer_checks_the_object_the_fingers_grasp(overrides, message):
    scenario = load_scenario(overrides=overrides or ["scene.object="],
                             defaults=transfer.default_scenario())
    with pytest.raises(ScenarioError, match=message):
        transfer.check_scenario(scenario)


def test_an_object_touching_an_open_dome_passes():
    # The weight change's cup, 40 mm wide, 5 mm off the grasping point: its face at
    # -25 mm, exactly where the open dome (35 mm, radius 10 mm) stands.
    scenario = load_scenario(overrides=["scene.object_position_mm=[245, -200]"],
                             defaults=weight_change.default_scenario())
    weight_change.check_scenario(scenario)


def test_wide_objects_pass_when_the_fingers_open_wider():
    scenario = load_scenario(overrides=[
        "scene.object=box", "scene.object_width_mm=75",
        "finger_controller.initial_fingertip_x_FG=[0.048, -0.048]"])
    transfer.check_scenario(scenario)


def test_no_object_with_the_users_own_directives_is_refused_in_one_line(tmp_path,
                                                                        capsys):
    cup = write_sdf(tmp_path)
    (tmp_path / "scene.yaml").write_text(f"""
scene: {{object: ''}}
directives:
- add_model: {{name: arm, file: package://tactile_drake/arm.sdf}}
- add_weld: {{parent: world, child: arm::torso, X_PC: {{translation: [0, 0, 0.24]}}}}
- add_model: {{name: floor, file: package://tactile_drake/objects/floor.sdf}}
- add_weld: {{parent: world, child: floor::body}}
- add_model: {{name: my_cup, file: {cup.as_uri()}}}
""")
    assert main(["run", "transfer", "--scenario", str(tmp_path / "scene.yaml"),
                 "--out", str(tmp_path / "run"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "'scene.object' must name the object" in err
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize("shape", ["box", "cylinder"])
def test_a_parametric_object_rests_on_the_floor_with_its_mass(shape):
    scenario = load_scenario(overrides=[
        f"scene.object={shape}", "scene.object_width_mm=30", "scene.object_height_mm=70",
        "scene.object_mass_kg=0.12", "scene.object_mass_scale=1.5"])
    X_AG_O, station = _object_pose_in_AG(scenario.station_config())
    # Floor at x_AG = 0.24 (down is +x_AG); its centre 35 mm above it.
    np.testing.assert_allclose(X_AG_O.translation(), [0.205, 0.25, -0.2], atol=1e-9)
    assert station.object_body.default_mass() == pytest.approx(0.18)
    assert station.plant.GetModelInstanceName(station.object_instance) == shape


def test_a_users_file_loads_with_its_own_link_name_and_scaled_mass(tmp_path):
    path = write_sdf(tmp_path, model="floor")  # a model name the scene already has
    scenario = load_scenario(overrides=[f"scene.object={path}",
                                        "scene.object_mass_scale=0.5"])
    X_AG_O, station = _object_pose_in_AG(scenario.station_config())
    assert station.object_body.name() == "shell"
    assert station.object_body.default_mass() == pytest.approx(0.03)
    assert X_AG_O.translation()[0] == pytest.approx(0.24 - 0.03)


def test_a_users_sdf_cylinder_transfers_from_the_command_line_and_reanalyses(
        tmp_path, capsys, monkeypatch):
    write_sdf(tmp_path, name="my_cylinder.sdf", model="my_cylinder", link="can")
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "run"
    assert main(["run", "transfer", "--object", "my_cylinder.sdf", "--out", str(out),
                 "--quiet"]) == 0
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["object"] == str(tmp_path / "my_cylinder.sdf")
    assert metrics["success"] and metrics["stiffness_class"] == "hard"
    assert max(metrics["peak_total_normal_force_N"]) <= 1.8
    monkeypatch.chdir("/")
    capsys.readouterr()
    assert main(["analyze", str(out)]) == 0
    assert "none changed" in capsys.readouterr().out
    run = load_run(out)
    assert run.scenario.scene.object == str(tmp_path / "my_cylinder.sdf")
    assert run.truth.p_AG_O.shape[1] == 3


def test_a_package_url_of_a_users_package_on_ros_package_path(tmp_path, monkeypatch):
    (tmp_path / "my_objects").mkdir()
    write_sdf(tmp_path / "my_objects")
    (tmp_path / "my_objects" / "package.xml").write_text(
        '<?xml version="1.0"?><package format="2"><name>my_objects</name>'
        '<version>0.0.1</version><description>cups</description>'
        '<maintainer email="me@example.invalid">me</maintainer><license>BSD</license>'
        '</package>')
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(tmp_path))
    scenario = load_scenario(overrides=["scene.object=package://my_objects/cup.sdf"])
    X_AG_O, station = _object_pose_in_AG(scenario.station_config())
    assert station.object_body.name() == "shell"


@pytest.mark.parametrize("overrides, holdable", [
    # 150 g, friction 0.5 with the 0.8 fingertips (0.615): 1.47 N <= 1.6 x 0.615 x 1.8.
    (["scene.object_mass_kg=0.15", "scene.object_friction=0.5"], True),
    # 250 g, friction 0.4 (0.533): 2.45 N > 1.54 N.
    (["scene.object_mass_kg=0.25", "scene.object_friction=0.4"], False),
])
def test_feasibility_is_the_weight_two_fingers_hold_at_the_pairs_friction(overrides,
                                                                          holdable):
    from tactile_drake.analysis.transfer_metrics import feasibility
    from tactile_drake.station.objects import object_spec
    scenario = load_scenario(overrides=["scene.object=box", *overrides])
    facts = feasibility(scenario, object_spec(scenario.scene))
    mu = 2 * 0.8 * scenario.scene.object_friction / (0.8 + scenario.scene.object_friction)
    assert facts["combined_friction"] == pytest.approx(mu)
    assert facts["holdable"] is holdable and facts["feasible"] is holdable
    # The arm carries the object (20 mm below the hand) up to B raised by carry_lift
    # 30 mm and 90 mm: 160 mm.
    assert facts["highest_carry_mm"] == pytest.approx(160.0)
    high = load_scenario(overrides=["scene.place_surface_height_mm=100"])
    assert feasibility(high, object_spec(high.scene))["surface_reachable"]
