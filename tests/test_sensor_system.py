"""OpticalTactileSensor: the LeafSystem alone (FixValue'd contact results from a pressed
dome, one periodic update), then the press rig end to end: normal loads from 0.05 to 2 N,
an off-pole contact, a tangential load and a torsional moment (issue 3)."""

import numpy as np
import pytest
from pydrake.geometry import FrameId, FramePoseVector
from pydrake.math import RigidTransform
from pydrake.multibody.plant import ContactResults
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from tactile_drake.sensor.config import SensorConfig
from tactile_drake.sensor.image_processing import process_image
from tactile_drake.sensor.system import OpticalTactileSensor, add_sensor
from tactile_drake.station.builder import AddStation, MakeStation
from tactile_drake.station.config import press_rig_config

N = 41


def _rig(object_name="wood_block", tilt_deg=0.0):
    builder = DiagramBuilder()
    station = AddStation(builder, press_rig_config(object_name, tilt_deg))
    sensor = add_sensor(builder, station, "rig_sensor", SensorConfig())
    builder.ExportInput(station.plant.get_actuation_input_port(station.press_rig), "u")
    diagram = builder.Build()
    simulator = Simulator(diagram)
    return diagram, station, sensor, simulator


def _press(simulator, diagram, u, until):
    diagram.GetInputPort("u").FixValue(simulator.get_mutable_context(), u)
    simulator.AdvanceTo(until)


def _outputs(sensor, simulator):
    context = sensor.GetMyContextFromRoot(simulator.get_context())
    out = {name: sensor.GetOutputPort(name).Eval(context)
           for name in ("measured_forces", "displacements", "true_loads", "true_wrench",
                        "G", "sample_index", "centroids")}
    out["measured_forces"] = out["measured_forces"].reshape(N, 3)
    out["true_loads"] = out["true_loads"].reshape(N, 3)
    out["displacements"] = out["displacements"].reshape(N, 2)
    out["image"] = sensor.GetOutputPort("image").Eval(context).data[:, :, 0]
    return out


def test_contract_and_one_update_with_fixed_inputs():
    config = SensorConfig()
    layout, optics = config.make_layout(), config.make_optics()
    calibration = config.load_calibration(layout, optics)
    # Contact results of a dome pressed with 1 N, taken from the rig's plant.
    diagram, station = MakeStation(press_rig_config())
    simulator = Simulator(diagram)
    diagram.GetInputPort("press_rig.actuation").FixValue(simulator.get_mutable_context(),
                                                         [0, 0, -1.0, 0])
    simulator.AdvanceTo(0.5)
    plant_context = station.plant.GetMyContextFromRoot(simulator.get_context())
    results = station.plant.get_contact_results_output_port().Eval(plant_context)
    poses = station.plant.get_geometry_pose_output_port().Eval(plant_context)
    frame = station.sensor_frames["rig_sensor"]
    sensor = OpticalTactileSensor(station.plant.GetBodyFrameIdOrThrow(frame.body().index()),
                                  frame.GetFixedPoseInBodyFrame(),
                                  station.dome_geometry_ids["rig_sensor"], layout, optics,
                                  calibration, period=0.1)
    assert sensor.num_input_ports() == 2 and sensor.num_output_ports() == 10
    sizes = {"measured_forces": 3 * N, "force_S": 3, "moment_S": 3, "centroids": 2 * N,
             "displacements": 2 * N, "G": N, "true_loads": 3 * N, "true_wrench": 6,
             "sample_index": 1}
    for name, size in sizes.items():
        assert sensor.GetOutputPort(name).size() == size
    simulator = Simulator(sensor)
    context = simulator.get_mutable_context()
    sensor.GetInputPort("contact_results").FixValue(context, results)
    sensor.GetInputPort("geometry_poses").FixValue(context, poses)
    simulator.AdvanceTo(0.05)  # the periodic update at t = 0
    F = sensor.GetOutputPort("measured_forces").Eval(context).reshape(N, 3)
    truth = sensor.GetOutputPort("true_loads").Eval(context).reshape(N, 3)
    assert sensor.GetOutputPort("sample_index").Eval(context)[0] == 1
    assert np.argmax(F[:, 2]) == np.argmax(truth[:, 2]) == 0  # the polar element
    assert F[:, 2].sum() == pytest.approx(truth[:, 2].sum(), rel=0.05)
    f_S = sensor.GetOutputPort("true_wrench").Eval(context)[:3]
    assert np.allclose(f_S, [0, 0, -(1.0 + 9.81 * 0.002)], atol=1e-3)  # + the rig's weight


def test_image_port_is_the_image_the_sample_was_measured_from():
    diagram, station, sensor, simulator = _rig()
    context = sensor.GetMyContextFromRoot(simulator.get_context())
    background = sensor.GetOutputPort("image").Eval(context).data[:, :, 0]
    assert background.dtype == np.uint8 and background.shape == (200, 200)
    assert np.all(background == SensorConfig().make_optics().background_level)
    _press(simulator, diagram, [0, 0, -1.0, 0], 0.45)
    out = _outputs(sensor, simulator)
    config = SensorConfig()
    layout, optics = config.make_layout(), config.make_optics()
    processed = process_image(out["image"], layout, optics)
    np.testing.assert_array_equal(processed["G"], out["G"])
    np.testing.assert_array_equal(processed["centroid_mm"] * 1e-3,
                                  out["centroids"].reshape(N, 2))
    assert (out["G"] > 0).sum() >= 5


def _sensor_without_contact(until_s):
    """A default sensor alone, its dome touching nothing, simulated to until_s."""
    config = SensorConfig()
    layout, optics = config.make_layout(), config.make_optics()
    sensor = OpticalTactileSensor(FrameId.get_new_id(), RigidTransform(), None, layout,
                                  optics, config.load_calibration(layout, optics))
    simulator = Simulator(sensor)
    context = simulator.get_mutable_context()
    sensor.GetInputPort("contact_results").FixValue(context, ContactResults())
    sensor.GetInputPort("geometry_poses").FixValue(context, FramePoseVector())
    simulator.AdvanceTo(until_s)
    return sensor, context


def test_no_contact_reads_zero():
    sensor, context = _sensor_without_contact(0.25)  # three samples
    assert sensor.GetOutputPort("sample_index").Eval(context)[0] == 3
    assert np.all(sensor.GetOutputPort("measured_forces").Eval(context) == 0)
    assert np.all(sensor.GetOutputPort("displacements").Eval(context) == 0)
    assert np.all(sensor.GetOutputPort("true_loads").Eval(context) == 0)


def test_a_sample_without_contact_outputs_what_the_full_sample_computes():
    # The update writes no-contact values taken once; they are sample()'s, bit for bit.
    sensor, context = _sensor_without_contact(0.15)  # two samples
    s, truth, measured = sensor.sample(ContactResults(), RigidTransform(), None, 1)
    expected = {"measured_forces": measured["forces_E"], "G": measured["G"],
                "centroids": measured["centroid_mm"] * 1e-3,
                "displacements": measured["displacement_mm"] * 1e-3,
                "true_loads": truth["loads_E"],
                "true_wrench": np.concatenate([s.f_S, s.m_S_So]), "sample_index": [2.0]}
    for name, value in expected.items():
        np.testing.assert_array_equal(sensor.GetOutputPort(name).Eval(context),
                                      np.reshape(value, -1), err_msg=name)


@pytest.mark.parametrize("press_N", [0.05, 0.2, 0.5, 1.0, 2.0])
def test_pole_press_measures_the_plant_normal_force(press_N):
    diagram, station, sensor, simulator = _rig()
    weight = 9.81 * 0.002  # the rig's moving carriage and dome
    _press(simulator, diagram, [0, 0, -(press_N - weight), 0], 0.8)
    out = _outputs(sensor, simulator)
    plant_normal = -out["true_wrench"][2]  # z_S is the pole, pressed along -z_S
    assert plant_normal == pytest.approx(press_N, rel=0.01)
    assert out["measured_forces"][:, 2].sum() == pytest.approx(plant_normal, rel=0.05)
    assert np.argmax(out["measured_forces"][:, 2]) == 0


def test_contact_at_40_degrees_loads_that_ring_and_azimuth():
    diagram, station, sensor, simulator = _rig(tilt_deg=40.0)
    layout = SensorConfig().make_layout()
    n_W = np.array([np.sin(np.radians(40.0)), 0.0, np.cos(np.radians(40.0))])
    force = -1.0 * n_W  # press along the tilted surface's normal
    _press(simulator, diagram, [force[0], force[1], force[2], 0.0], 0.8)
    out = _outputs(sensor, simulator)
    i = int(np.argmax(out["measured_forces"][:, 2]))
    assert np.degrees(layout.theta[i]) == pytest.approx(40.0)
    # The touch point is on the dome toward the surface: its azimuth in S.
    X_WS = station.sensor_frames["rig_sensor"].CalcPoseInWorld(
        station.plant.GetMyContextFromRoot(simulator.get_context()))
    touch_S = X_WS.rotation().inverse() @ (-n_W)
    phi_touch = np.arctan2(touch_S[1], touch_S[0])
    assert abs(np.angle(np.exp(1j * (layout.phi[i] - phi_touch)))) <= np.pi / 16 + 1e-9


def _loaded_displacements(out, min_force=0.02):
    loaded = out["measured_forces"][:, 2] > min_force
    return loaded, out["displacements"]


def test_tangential_load_through_the_centre_gives_one_direction():
    diagram, station, sensor, simulator = _rig()
    _press(simulator, diagram, [0, 0, -1.0, 0], 0.55)
    # A step in shear along x_W; the sample at 0.6 s sees it.
    _press(simulator, diagram, [0.25, 0, -1.0, 0], 0.65)
    out = _outputs(sensor, simulator)
    layout = SensorConfig().make_layout()
    loaded, d = _loaded_displacements(out)
    # Elements whose displacement stands clear of the noise (3 sigma, ~1.5 um).
    moved = loaded & (np.linalg.norm(d, axis=1) > 1.5e-6)
    assert moved.sum() >= 5
    assert np.linalg.norm(d, axis=1).max() > 0.004e-3  # the step reads as slip
    # The load on the dome (the block's friction holds it back), in each element's
    # tangent plane, the plane of (dx_G, dy_G).
    f_S = out["true_wrench"][:3]
    t_S = f_S - f_S[2] * np.array([0.0, 0.0, 1.0])
    for i in np.flatnonzero(moved):
        t_E = layout.R_S_E[i].T @ t_S
        angle = np.degrees(np.arccos(d[i] @ t_E[:2] / np.linalg.norm(d[i])
                                     / np.linalg.norm(t_E[:2])))
        assert angle <= 15.0


def test_torsional_moment_gives_a_rotational_pattern():
    diagram, station, sensor, simulator = _rig()
    _press(simulator, diagram, [0, 0, -1.5, 0], 0.55)
    _press(simulator, diagram, [0, 0, -1.5, 0.002], 0.65)  # twist about the pole
    out = _outputs(sensor, simulator)
    layout = SensorConfig().make_layout()
    loaded, d = _loaded_displacements(out)
    ring = loaded & (layout.theta > 0)
    assert ring.sum() >= 4
    # Tangential: along y_E (azimuthal), all with one sign.
    tangential = np.abs(d[ring, 1]) > 3 * np.abs(d[ring, 0])
    assert np.all(tangential)
    assert len(set(np.sign(d[ring, 1]))) == 1


def test_non_positive_period_is_refused_at_construction():
    config = SensorConfig()
    layout, optics = config.make_layout(), config.make_optics()
    with pytest.raises(ValueError, match="period must be > 0"):
        OpticalTactileSensor(FrameId.get_new_id(), RigidTransform(), None, layout, optics,
                             config.load_calibration(layout, optics), period=0.0)
    from tactile_drake.experiments.scenario import ScenarioError, load_scenario
    with pytest.raises(ScenarioError,
                       match=r"'sensor.period' must be a number within \[0.005, 1\] s"):
        load_scenario(overrides=["sensor.period=0"])
