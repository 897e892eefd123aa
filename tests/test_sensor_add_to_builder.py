"""OpticalTactileSensor.AddToBuilder in diagrams built by hand: the documented ports, each
misuse refused at build time in one sentence, domes of other radii, two sensors on a
user's own gripper, the noise seed per context and the image for Drake's ImageWriter."""

import re

import numpy as np
import pytest
from pydrake.geometry import (AddCompliantHydroelasticProperties, AddContactMaterial,
                              AddRigidHydroelasticProperties, Box, Convex, GeometryId,
                              ProximityProperties, Sphere)
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import (AddMultibodyPlant, CoulombFriction,
                                     MultibodyPlantConfig)
from pydrake.multibody.tree import PrismaticJoint, SpatialInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource
from pydrake.systems.sensors import ImageWriter, PixelType

import sensor_in_your_diagram as example
import tactile_drake
from tactile_drake.errors import SensorSetupError
from tactile_drake.sensor import OpticalTactileSensor, SensorConfig

R = 0.010
POLE_DOWN = RigidTransform(RollPitchYaw(np.pi, 0.0, 0.0), [0.0, 0.0, 0.0])


def _compliant():
    props = ProximityProperties()
    AddCompliantHydroelasticProperties(0.005, 1e6, props)
    AddContactMaterial(dissipation=5.0, friction=CoulombFriction(0.8, 0.8),
                       properties=props)
    return props


def _rigid():
    props = ProximityProperties()
    AddRigidHydroelasticProperties(0.01, props)
    return props


def _fingertip(radius=R, dome=_compliant, X_BG=POLE_DOWN, contact_model=None,
               slab=_rigid, shape=None):
    """(builder, plant, scene_graph, fingertip body, dome id, slab id): the example's
    sphere (or `shape`) over a slab, with the dome's properties, pose and plant as
    given."""
    builder = DiagramBuilder()
    config = MultibodyPlantConfig(time_step=0.001)
    if contact_model:
        config.contact_model = contact_model
    plant, scene_graph = AddMultibodyPlant(config, builder)
    slab_id = plant.RegisterCollisionGeometry(
        plant.world_body(), RigidTransform([0.0, 0.0, -0.01]), Box(0.1, 0.1, 0.02), "slab",
        slab())
    tip = plant.AddRigidBody("fingertip", SpatialInertia.SolidSphereWithMass(0.01, radius))
    plant.AddJoint(PrismaticJoint("press", plant.world_frame(), tip.body_frame(),
                                  [0.0, 0.0, 1.0]))
    dome_id = plant.RegisterCollisionGeometry(tip, X_BG, shape or Sphere(radius), "dome",
                                              dome())
    plant.Finalize()
    return builder, plant, scene_graph, tip, dome_id, slab_id


def _add(setup, **kwargs):
    builder, plant, scene_graph, tip = setup[:4]
    return OpticalTactileSensor.AddToBuilder(builder, plant, scene_graph, tip, **kwargs)


def test_the_docstring_port_block_names_every_port_with_its_size():
    sensor = _add(_fingertip())
    doc = OpticalTactileSensor.__doc__
    block = re.search(r"input_ports:\n(.*?)output_ports:\n(.*?)\n\n", doc, re.S)
    inputs, outputs = (re.findall(r"- (\w+)", part) for part in block.groups())
    assert inputs == [sensor.get_input_port(i).get_name()
                      for i in range(sensor.num_input_ports())]
    assert outputs == [sensor.get_output_port(i).get_name()
                       for i in range(sensor.num_output_ports())]
    # One line per port: name: size; units; frame; rate.
    lines = {name: size for name, size, *_ in re.findall(
        r"^    - (\w+): ([^;]+); ([^;]+); ([^;]+); ([^;]+)\.$", doc, re.M)}
    assert sorted(lines) == sorted(inputs + outputs)
    n = sensor.num_elements
    for name, size in lines.items():
        port = (sensor.GetInputPort(name) if name in inputs else sensor.GetOutputPort(name))
        if size.startswith("abstract"):
            assert port.get_data_type().name == "kAbstractValued", name
        else:
            assert port.size() == eval(size.replace("N", f"*{n}").lstrip("*")), name
    # The constructor documents every argument.
    import inspect
    init_doc = OpticalTactileSensor.__init__.__doc__
    for argument in list(inspect.signature(OpticalTactileSensor.__init__).parameters)[1:]:
        assert f"{argument}:" in init_doc, argument
    add_doc = OpticalTactileSensor.AddToBuilder.__doc__
    for argument in inspect.signature(OpticalTactileSensor.AddToBuilder).parameters:
        assert f"{argument}:" in add_doc, argument


def test_exported_from_the_package_and_the_sensor_package():
    assert tactile_drake.OpticalTactileSensor is OpticalTactileSensor
    assert tactile_drake.SensorConfig is SensorConfig


def test_finds_the_dome_and_puts_S_at_its_centre_along_the_pole():
    setup = _fingertip()
    sensor = _add(setup)
    assert sensor.get_name() == "fingertip_tactile_sensor"
    assert sensor.X_BS.IsExactlyEqualTo(POLE_DOWN)


@pytest.mark.parametrize("case, kwargs, setup_kwargs, message", [
    ("identity S frame", {"X_BS": RigidTransform()}, {},
     r"the sensor frame S's z axis is 180 deg from the pole of the dome on body "
     r"'fingertip'"),
    ("S 3 mm off the centre", {"X_BS": POLE_DOWN @ RigidTransform([0.003, 0.0, 0.0])}, {},
     r"the sensor frame S is 3 mm from the centre of the dome on body 'fingertip' "
     r"\(at most 0.1 mm\)"),
    ("a 15 mm sphere with the 10 mm layout", {}, {"radius": 0.015},
     r"the dome geometry 'dome' on body 'fingertip' is a sphere of radius 15 mm, but "
     r"the sensor is configured for 10 mm"),
    ("no hydroelastic properties", {}, {"dome": ProximityProperties},
     r"the dome geometry 'dome' on body 'fingertip' has no hydroelastic properties"),
    ("a rigid hydroelastic dome", {}, {"dome": _rigid},
     r"the dome geometry 'dome' on body 'fingertip' is rigid hydroelastic"),
    ("point contact", {}, {"contact_model": "point"},
     r"the plant's contact model is point contact"),
    ("a partner without hydroelastic properties", {}, {"slab": ProximityProperties},
     r"geometry 'slab' can touch the dome on body 'fingertip' but has no hydroelastic "
     r"properties"),
    ("a 15 mm sensor with the 10 mm calibration", {"config": SensorConfig(
        dome_radius_m=0.015)}, {"radius": 0.015},
     r"sensor 'fingertip_tactile_sensor' on body 'fingertip': calibration file "
     r".*calibration.json was made for different layout parameters: radius_m is 0.01 "
     r"there but 0.015 here \(a 10 mm dome there, 15 mm here\)"),
])
def test_misuse_is_refused_in_one_sentence(case, kwargs, setup_kwargs, message):
    with pytest.raises(SensorSetupError, match=message):
        _add(_fingertip(**setup_kwargs), **kwargs)


def test_a_wrong_geometry_id_is_refused():
    setup = _fingertip()
    with pytest.raises(SensorSetupError,
                       match=r"geometry 'slab' is on frame 'world', not on body "
                             r"'fingertip'"):
        _add(setup, dome_geometry_id=setup[5])
    with pytest.raises(SensorSetupError, match=r"is not a geometry of this scene graph"):
        _add(setup, dome_geometry_id=GeometryId.get_new_id())


def test_an_unfinalized_plant_and_a_bad_config_are_refused():
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.001), builder)
    with pytest.raises(SensorSetupError, match="the plant must be finalized"):
        OpticalTactileSensor.AddToBuilder(builder, plant, scene_graph, plant.world_body())
    with pytest.raises(SensorSetupError, match=r"'sensor.dome_radius_m' must be a number "
                                               r"within \[0.005, 0.02\] m, got 0.03"):
        _add(_fingertip(), config=SensorConfig(dome_radius_m=0.03))


def _hemisphere_obj(path, radius, n_polar=8, n_azimuth=24):
    """A closed hemisphere mesh (OBJ) about its frame's origin, bulging toward +z."""
    vertices = [(0.0, 0.0, radius)] + [
        (radius * np.sin(theta) * np.cos(phi), radius * np.sin(theta) * np.sin(phi),
         radius * np.cos(theta))
        for theta in np.linspace(0, np.pi / 2, n_polar + 1)[1:]
        for phi in np.linspace(0, 2 * np.pi, n_azimuth, endpoint=False)] + [(0, 0, 0)]
    ring = [[0] * n_azimuth] + [[1 + i * n_azimuth + j for j in range(n_azimuth)]
                                for i in range(n_polar)]
    faces = []
    for upper, lower in zip(ring, ring[1:]):
        for j in range(n_azimuth):
            k = (j + 1) % n_azimuth
            faces += [(upper[j], lower[j], lower[k]), (upper[j], lower[k], upper[k])]
    faces += [(len(vertices) - 1, ring[-1][(j + 1) % n_azimuth], ring[-1][j])
              for j in range(n_azimuth)]
    path.write_text("".join(f"v {x:.9f} {y:.9f} {z:.9f}\n" for x, y, z in vertices)
                    + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in faces
                              if len({a, b, c}) == 3))
    return Convex(str(path))


def test_a_compliant_hemisphere_is_a_dome(tmp_path):
    setup = _fingertip(shape=_hemisphere_obj(tmp_path / "hemisphere.obj", R))
    sensor = _add(setup)
    assert sensor.X_BS.IsExactlyEqualTo(POLE_DOWN)
    with pytest.raises(SensorSetupError,
                       match=r"the dome geometry 'dome' on body 'fingertip' is not a "
                             r"hemisphere about its frame's origin bulging toward the pole "
                             r"\[0.0, 0.0, -1.0\]"):
        _add(_fingertip(shape=_hemisphere_obj(tmp_path / "h2.obj", R)),
             config=SensorConfig(pole_direction_G=[0.0, 0.0, -1.0]))
    with pytest.raises(SensorSetupError, match=r"its hull reaches 12 mm from the origin"):
        _add(_fingertip(shape=_hemisphere_obj(tmp_path / "h3.obj", 0.012)))
    with pytest.raises(SensorSetupError, match=r"is a Box, not a sphere or a hemisphere"):
        _add(_fingertip(shape=Box(0.02, 0.02, 0.02)))


@pytest.fixture(scope="module")
def ten_mm_press():
    diagram, plant, sensor = example.build(0.010, 1.196)
    return example.simulate(diagram, sensor)


def _force_error(out):
    true = out["true_wrench"][:3]
    return np.linalg.norm(out["force_S"] - true) / np.linalg.norm(true)


def test_the_example_press_is_measured_in_S(ten_mm_press):
    out = ten_mm_press
    assert out["true_wrench"][2] == pytest.approx(-1.196, rel=1e-3)  # along -z_S
    assert _force_error(out) < 0.01


@pytest.mark.parametrize("radius_m", [0.0075, 0.015])
def test_other_radii_measure_a_press_as_the_10_mm_dome_does(ten_mm_press, radius_m):
    """Within 1 % of the plant's force, the bound the 10 mm dome meets (0.3 % here),
    and the same number of loaded elements (the sensor scales with its dome)."""
    diagram, plant, sensor = example.build(radius_m, 1.196)
    out = example.simulate(diagram, sensor)
    assert out["true_wrench"][2] == pytest.approx(-1.196, rel=1e-3)
    assert _force_error(out) < 0.01
    loaded = (out["measured_forces"].reshape(-1, 3)[:, 2] > 0).sum()
    assert loaded == (ten_mm_press["measured_forces"].reshape(-1, 3)[:, 2] > 0).sum()


def _gripper(push_N):
    """Two fingertips on horizontal prismatic joints, each dome's pole toward a block
    welded between them, pressed with push_N[0] and push_N[1]."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.001),
                                           builder)
    block = _rigid()
    AddContactMaterial(friction=CoulombFriction(0.8, 0.8), properties=block)
    plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform(),
                                    Box(0.02, 0.04, 0.04), "block", block)
    tips = []
    for name, side in (("left", -1.0), ("right", 1.0)):
        tip = plant.AddRigidBody(f"{name}_tip", SpatialInertia.SolidSphereWithMass(0.01, R))
        joint = plant.AddJoint(PrismaticJoint(
            f"{name}_slide", plant.world_frame(), tip.body_frame(), [1.0, 0.0, 0.0],
            damping=2.0))
        joint.set_default_translation(side * (0.01 + R + 0.0005))
        plant.AddJointActuator(f"{name}_slide", joint)
        # z_G (the pole) along -side x_W: toward the block.
        X_BG = RigidTransform(RollPitchYaw(0.0, -side * np.pi / 2, 0.0), [0.0, 0.0, 0.0])
        plant.RegisterCollisionGeometry(tip, X_BG, Sphere(R), "dome", _compliant())
        tips.append(tip)
    plant.Finalize()
    sensors = [OpticalTactileSensor.AddToBuilder(builder, plant, scene_graph, tip, seed=k)
               for k, tip in enumerate(tips)]
    push = builder.AddSystem(ConstantVectorSource([push_N[0], -push_N[1]]))
    builder.Connect(push.get_output_port(), plant.get_actuation_input_port())
    return builder.Build(), sensors


def test_two_sensors_on_a_users_two_finger_gripper():
    diagram, sensors = _gripper((1.0, 0.5))
    simulator = Simulator(diagram)
    simulator.AdvanceTo(0.5)
    assert [s.get_name() for s in sensors] == ["left_tip_tactile_sensor",
                                               "right_tip_tactile_sensor"]
    for sensor, push in zip(sensors, (1.0, 0.5)):
        context = sensor.GetMyContextFromRoot(simulator.get_context())
        true = sensor.GetOutputPort("true_wrench").Eval(context)[:3]
        measured = sensor.GetOutputPort("force_S").Eval(context)
        np.testing.assert_allclose(true, [0.0, 0.0, -push], atol=0.01 * push)
        assert np.linalg.norm(measured - true) < 0.02 * push


def test_each_context_draws_its_own_noise_from_its_seed(ten_mm_press):
    diagram, plant, sensor = example.build(0.010, 1.196)
    forces = []
    for seed in (None, 7, 7, 8):
        simulator = Simulator(diagram)
        if seed is not None:
            sensor.set_noise_seed(sensor.GetMyMutableContextFromRoot(
                simulator.get_mutable_context()), seed)
        simulator.AdvanceTo(0.5)
        context = sensor.GetMyContextFromRoot(simulator.get_context())
        assert sensor.get_noise_seed(context) == (0 if seed is None else seed)
        forces.append(sensor.GetOutputPort("measured_forces").Eval(context))
    np.testing.assert_array_equal(forces[0], ten_mm_press["measured_forces"])
    np.testing.assert_array_equal(forces[1], forces[2])
    assert not np.array_equal(forces[1], forces[3])
    assert not np.array_equal(forces[0], forces[1])
    with pytest.raises(ValueError, match="noise seed must be an integer"):
        sensor.set_noise_seed(diagram.CreateDefaultContext(), -1)


def test_drakes_image_writer_saves_the_image(tmp_path):
    builder = DiagramBuilder()
    plant, sensor = example.add_press(builder)
    writer = builder.AddSystem(ImageWriter())
    port = writer.DeclareImageInputPort(PixelType.kGrey8U, "tactile",
                                        str(tmp_path / "tactile_{count:03}"), 0.25, 0.3)
    builder.Connect(sensor.GetOutputPort("image"), port)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(0.55)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tactile_000.png",
                                                          "tactile_001.png"]
    context = sensor.GetMyContextFromRoot(simulator.get_context())
    image = sensor.GetOutputPort("image").Eval(context)
    assert (image.width(), image.height()) == (200, 200)
    assert (image.data > SensorConfig().make_optics().background_level + 50).any()


def _body_with(shapes):
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.001), builder)
    tip = plant.AddRigidBody("fingertip", SpatialInertia.SolidSphereWithMass(0.01, R))
    ids = [plant.RegisterCollisionGeometry(tip, POLE_DOWN, shape, name, _compliant())
           for name, shape in shapes]
    plant.Finalize()
    return (builder, plant, scene_graph, tip), ids


def test_the_dome_is_found_by_name_or_as_the_only_sphere():
    setup, ids = _body_with([("dome", Box(0.01, 0.01, 0.01)), ("tip", Sphere(R))])
    with pytest.raises(SensorSetupError, match="'dome' on body 'fingertip' is a Box"):
        _add(setup)  # the name first
    setup, ids = _body_with([("nail", Box(0.01, 0.01, 0.01)), ("tip", Sphere(R))])
    assert _add(setup).dome_geometry_id == ids[1]
    setup, ids = _body_with([("a", Sphere(R)), ("b", Sphere(R))])
    with pytest.raises(SensorSetupError,
                       match=r"body 'fingertip' has 2 collision geometries \('a', 'b'\) and "
                             r"none is its only sphere or named 'dome': pass "
                             r"dome_geometry_id"):
        _add(setup)
    assert _add(setup, dome_geometry_id=ids[1]).dome_geometry_id == ids[1]
    setup, ids = _body_with([])
    with pytest.raises(SensorSetupError, match="body 'fingertip' has no collision geometry"):
        _add(setup)


def test_the_command_line_refuses_a_sensor_the_arms_domes_do_not_fit(tmp_path, capsys):
    from tactile_drake.app.cli import main
    calibration = SensorConfig(dome_radius_m=0.015).calibrate().save(tmp_path / "c.json")
    assert main(["run", "transfer", "--out", str(tmp_path / "run"), "--quiet",
                 "--set", "sensor.dome_radius_m=0.015",
                 "--set", f"sensor.calibration_file={calibration}"]) == 2
    assert capsys.readouterr().err.strip() == (
        "tactile-drake: error: the dome geometry 'arm::dome' on body 'finger1_link3' is a "
        "sphere of radius 10 mm, but the sensor is configured for 15 mm "
        "(SensorConfig.dome_radius_m)")
