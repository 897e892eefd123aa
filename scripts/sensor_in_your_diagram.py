"""The optical tactile sensor in your own diagram: a compliant 10 mm sphere on a prismatic
joint, pressed onto a rigid slab, in a hand-built DiagramBuilder, with the sensor added by
OpticalTactileSensor.AddToBuilder. Prints the force the sensor measures beside the
plant's.

    python scripts/sensor_in_your_diagram.py [--radius-mm 15] [--press-N 1.196]
        [--html replay.html]
"""

import argparse

import numpy as np
from pydrake.geometry import (AddCompliantHydroelasticProperties, AddContactMaterial,
                              AddRigidHydroelasticProperties, Box, Meshcat,
                              MeshcatVisualizer, ProximityProperties, Sphere)
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import (AddMultibodyPlant, CoulombFriction,
                                     MultibodyPlantConfig)
from pydrake.multibody.tree import PrismaticJoint, SpatialInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from tactile_drake import OpticalTactileSensor, SensorConfig

FINGERTIP_MASS_KG = 0.01
GRAVITY = 9.81


def build(radius_m=0.010, press_N=1.196, calibration=None, meshcat=None):
    """(diagram, plant, sensor): add_press in a diagram of its own."""
    builder = DiagramBuilder()
    plant, sensor = add_press(builder, radius_m, press_N, calibration, meshcat)
    return builder.Build(), plant, sensor


def add_press(builder, radius_m=0.010, press_N=1.196, calibration=None, meshcat=None):
    """(plant, sensor) added to `builder`: the sphere B on a vertical prismatic joint, its
    centre 0.5 mm above the slab's top face (z_W = 0), pushed down so that it presses on
    the slab with press_N, and its tactile sensor."""
    plant, scene_graph = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=0.001, contact_model="hydroelastic_with_fallback"),
        builder)
    friction = CoulombFriction(0.8, 0.8)

    slab = ProximityProperties()
    AddRigidHydroelasticProperties(0.01, slab)
    AddContactMaterial(friction=friction, properties=slab)
    X_WSlab = RigidTransform([0.0, 0.0, -0.01])
    plant.RegisterCollisionGeometry(plant.world_body(), X_WSlab, Box(0.1, 0.1, 0.02),
                                    "slab", slab)
    plant.RegisterVisualGeometry(plant.world_body(), X_WSlab, Box(0.1, 0.1, 0.02),
                                 "slab_visual", [0.6, 0.5, 0.4, 1.0])

    tip = plant.AddRigidBody("fingertip", SpatialInertia.SolidSphereWithMass(
        FINGERTIP_MASS_KG, radius_m))
    press = plant.AddJoint(PrismaticJoint("press", plant.world_frame(), tip.body_frame(),
                                          [0.0, 0.0, 1.0], damping=2.0))
    press.set_default_translation(radius_m + 0.0005)
    plant.AddJointActuator("press", press)
    dome = ProximityProperties()
    AddCompliantHydroelasticProperties(resolution_hint=0.5 * radius_m,
                                       hydroelastic_modulus=1e6, properties=dome)
    AddContactMaterial(dissipation=5.0, friction=friction, properties=dome)
    # The dome's frame G has its z axis, the sensor's pole, toward the slab.
    X_BG = RigidTransform(RollPitchYaw(np.pi, 0.0, 0.0), [0.0, 0.0, 0.0])
    plant.RegisterCollisionGeometry(tip, X_BG, Sphere(radius_m), "dome", dome)
    plant.RegisterVisualGeometry(tip, X_BG, Sphere(radius_m), "dome_visual",
                                 [0.9, 0.9, 0.95, 0.6])
    plant.Finalize()

    config = SensorConfig(dome_radius_m=radius_m)
    if calibration is None and radius_m != SensorConfig().dome_radius_m:
        calibration = config.calibrate()  # the packaged one is the 10 mm dome's
    sensor = OpticalTactileSensor.AddToBuilder(builder, plant, scene_graph, tip, config,
                                               calibration=calibration, meshcat=meshcat)
    push = builder.AddSystem(ConstantVectorSource(
        [-(press_N - FINGERTIP_MASS_KG * GRAVITY)]))
    builder.Connect(push.get_output_port(), plant.get_actuation_input_port())
    if meshcat is not None:
        MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
    return plant, sensor


def simulate(diagram, sensor, duration_s=0.5):
    """The sensor's outputs after duration_s (the press settled): force_S, true_wrench,
    measured_forces (N, 3)."""
    simulator = Simulator(diagram)
    simulator.AdvanceTo(duration_s)
    context = sensor.GetMyContextFromRoot(simulator.get_context())
    return {name: sensor.GetOutputPort(name).Eval(context)
            for name in ("force_S", "moment_S", "true_wrench", "measured_forces")}


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--radius-mm", type=float, default=10.0,
                        help="the dome's radius (5-20 mm)")
    parser.add_argument("--press-N", type=float, default=1.196)
    parser.add_argument("--html", help="write a Meshcat replay (with the taxels) here")
    args = parser.parse_args()
    meshcat = Meshcat() if args.html else None
    diagram, plant, sensor = build(args.radius_mm * 1e-3, args.press_N, meshcat=meshcat)
    if meshcat is not None:
        meshcat.StartRecording()
    out = simulate(diagram, sensor)
    if meshcat is not None:
        meshcat.StopRecording()
        meshcat.PublishRecording()
        with open(args.html, "w") as f:
            f.write(meshcat.StaticHtml())
    measured, true = out["force_S"], out["true_wrench"][:3]
    F_z = out["measured_forces"].reshape(-1, 3)[:, 2]
    print(f"dome radius {args.radius_mm:g} mm, pressed with {args.press_N:g} N")
    print(f"  measured force on the dome, in S (force_S): {np.round(measured, 4)} N, "
          f"|f| = {np.linalg.norm(measured):.4f} N")
    print(f"  the plant's force on the dome (true_wrench): {np.round(true, 4)} N, "
          f"|f| = {np.linalg.norm(true):.4f} N")
    print(f"  error {np.linalg.norm(measured - true) / np.linalg.norm(true) * 100:.2f} %; "
          f"the elements' F_z summed: {F_z.sum():.4f} N ({(F_z > 0).sum()} elements "
          "loaded)")


if __name__ == "__main__":
    main()
