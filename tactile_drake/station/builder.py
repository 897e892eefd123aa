"""The station: StationConfig in, plant + scene graph (+ optional Meshcat) out. It knows
no sensor, controller or experiment.

`AddStation` adds the named systems into a caller's builder, so experiments can wire
sensors and controllers beside the plant; `MakeStation` wraps the same in a diagram with
dotted, exported port names for standalone use.
"""

import dataclasses as dc
import math

import numpy as np
from pydrake.geometry import (AddCompliantHydroelasticProperties, AddContactMaterial,
                              MeshcatVisualizer, MeshcatVisualizerParams,
                              ProximityProperties, Role, RoleAssign)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.meshcat import ContactVisualizer, ContactVisualizerParams
from pydrake.multibody.parsing import ModelDirectives, ProcessModelDirectives
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction
from pydrake.multibody.tree import WeldJoint
from pydrake.systems.framework import DiagramBuilder

from tactile_drake.arm import geometry as geo
from tactile_drake.sensor.mounting import find_dome_geometry
from tactile_drake.station.model_package import make_parser
from tactile_drake.station.objects import add_object_model, object_spec
from tactile_drake.errors import ScenarioError
from tactile_drake.station.config import StationConfig



@dc.dataclass
class StationHandles:
    """What experiments need from the station, kept by reference."""
    plant: object
    scene_graph: object
    arm: object = None  # ModelInstanceIndex, or None on the press rig
    press_rig: object = None
    object_instance: object = None
    object_body: object = None
    dome_geometry_ids: dict = dc.field(default_factory=dict)  # name -> GeometryId
    sensor_frames: dict = dc.field(default_factory=dict)  # name -> Frame (S)
    X_W_AG: RigidTransform = None
    meshcat_visualizer: object = None


def AddStation(builder, station_config, meshcat=None):
    """Add the plant, scene graph and (when given a Meshcat) the visualizers of a
    StationConfig (validated first)."""
    if not isinstance(station_config, StationConfig):
        raise TypeError(f"AddStation takes a StationConfig (Scenario.station_config()), "
                        f"got {type(station_config).__name__}")
    station_config.validate()
    plant, scene_graph = AddMultibodyPlant(station_config.plant_config, builder)
    plant.set_name("plant")
    scene_graph.set_name("scene_graph")
    parser = make_parser(plant)
    try:
        ProcessModelDirectives(ModelDirectives(directives=station_config.directives), parser)
    except RuntimeError as e:
        raise ScenarioError(f"directives: {e}") from None
    handles = StationHandles(plant=plant, scene_graph=scene_graph)
    if plant.HasModelInstanceNamed("arm"):
        handles.arm = plant.GetModelInstanceByName("arm")
        handles.X_W_AG = (_welded_pose_in_world(plant, plant.GetBodyByName("torso"))
                          @ plant.GetFrameByName("AG").GetFixedPoseInBodyFrame())
        _add_arm_scene(parser, plant, station_config.scene, handles)
        for finger in geo.FINGER_NAMES:
            name = geo.sensor_frame_name(finger)
            handles.sensor_frames[name] = plant.GetFrameByName(name)
            handles.dome_geometry_ids[name] = find_dome_geometry(
                plant, scene_graph.model_inspector(),
                plant.GetBodyByName(f"finger{finger}_link3"))
    elif plant.HasModelInstanceNamed("press_rig"):
        handles.press_rig = plant.GetModelInstanceByName("press_rig")
        _add_press_rig_scene(parser, plant, station_config.scene, handles)
        handles.sensor_frames["rig_sensor"] = plant.GetFrameByName("rig_sensor")
        handles.dome_geometry_ids["rig_sensor"] = find_dome_geometry(
            plant, scene_graph.model_inspector(), plant.GetBodyByName("rig_dome"))
    else:
        raise ScenarioError("directives: add a model named 'arm' (scenes/arm_on_floor."
                            "dmd.yaml) or 'press_rig' (scenes/press_rig.dmd.yaml)")
    _apply_fingertip_properties(plant, scene_graph, handles.dome_geometry_ids.values(),
                                station_config.fingertip)
    plant.Finalize()
    if handles.arm is not None and handles.object_body is not None \
            and not object_spec(station_config.scene).welded:
        plant.SetDefaultFloatingBaseBodyPose(handles.object_body,
                                             _object_pose(station_config.scene, handles))
    if meshcat is not None:
        if handles.X_W_AG is not None:  # look at the workspace in front of the shoulder
            meshcat.SetCameraPose(camera_in_world=[0.75, 0.65, 0.45],
                                  target_in_world=[0.25, 0.15, 0.03])
        handles.meshcat_visualizer = MeshcatVisualizer.AddToBuilder(
            builder, scene_graph, meshcat, MeshcatVisualizerParams())
        if station_config.meshcat.show_contact_forces:
            ContactVisualizer.AddToBuilder(builder, plant, meshcat,
                                           ContactVisualizerParams())
    return handles


def MakeStation(station_config, meshcat=None):
    """A diagram of the station with exported ports: `arm.desired_state` (or
    `press_rig.actuation`), `plant.state`, `plant.contact_results`, `plant.body_poses`."""
    builder = DiagramBuilder()
    handles = AddStation(builder, station_config, meshcat)
    plant = handles.plant
    if handles.arm is not None:
        builder.ExportInput(plant.get_desired_state_input_port(handles.arm),
                            "arm.desired_state")
    else:
        builder.ExportInput(plant.get_actuation_input_port(handles.press_rig),
                            "press_rig.actuation")
    builder.ExportOutput(plant.get_state_output_port(), "plant.state")
    builder.ExportOutput(plant.get_contact_results_output_port(), "plant.contact_results")
    builder.ExportOutput(plant.get_body_poses_output_port(), "plant.body_poses")
    diagram = builder.Build()
    diagram.set_name("station")
    return diagram, handles


def _welded_pose_in_world(plant, body):
    """X_WB of a body welded directly to the world (valid before Finalize)."""
    for index in plant.GetJointIndices():
        joint = plant.get_joint(index)
        if isinstance(joint, WeldJoint) and joint.child_body() == body \
                and joint.parent_body() == plant.world_body():
            X_WF = joint.frame_on_parent().GetFixedPoseInBodyFrame()
            X_BM = joint.frame_on_child().GetFixedPoseInBodyFrame()
            return X_WF @ joint.X_FM() @ X_BM.inverse()
    raise ScenarioError(f"directives: '{body.name()}' must be welded to the world")


def _floor_height_in_AG(handles):
    """x_AG of the floor's top face (the z_W = 0 plane): x_AG points along -z_W, so it is
    x_AG of the world origin."""
    return handles.X_W_AG.inverse().translation()[0]


def _point_on_floor_in_AG(handles, y_AG, z_AG, height_above_floor):
    """p_AG of the point at (y_AG, z_AG) standing `height_above_floor` (m) over the floor,
    given that x_AG is along -z_W."""
    return np.array([_floor_height_in_AG(handles) - height_above_floor, y_AG, z_AG])


def _add_arm_scene(parser, plant, scene, handles):
    X_W_AG = handles.X_W_AG
    if scene.place_surface_height_mm > 0:
        table = parser.AddModels(url="package://tactile_drake/objects/place_table.sdf")[0]
        y, z = np.asarray(scene.place_table_position_mm) * 1e-3
        p_W = X_W_AG @ _point_on_floor_in_AG(handles, y, z,
                                             scene.place_surface_height_mm * 1e-3)
        plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("body", table),
                         RigidTransform(p_W))
    spec = object_spec(scene)
    if spec is not None:
        handles.object_instance = add_object_model(parser, spec, scene.object_mass_scale)
        handles.object_body = plant.GetBodyByName(spec.body_name, handles.object_instance)
        if spec.welded:
            plant.WeldFrames(plant.world_frame(), handles.object_body.body_frame(),
                             _object_pose(scene, handles))
        elif scene.object_hydroelastic_margin_mm > 0:
            _set_hydroelastic_margin(plant, handles.scene_graph, handles.object_body,
                                     scene.object_hydroelastic_margin_mm * 1e-3)


def _set_hydroelastic_margin(plant, scene_graph, body, margin):
    """Drake's hydroelastic margin (m) on the body's collision geometries."""
    inspector = scene_graph.model_inspector()
    for gid in plant.GetCollisionGeometriesForBody(body):
        props = ProximityProperties(inspector.GetProximityProperties(gid))
        props.UpdateProperty("hydroelastic", "margin", margin)
        scene_graph.AssignRole(plant.get_source_id(), gid, props, RoleAssign.kReplace)


def _object_pose(scene, handles):
    spec = object_spec(scene)
    y, z = np.asarray(scene.object_position_mm) * 1e-3
    p_W = handles.X_W_AG @ _point_on_floor_in_AG(handles, y, z, spec.base_depth)
    return RigidTransform(RotationMatrix.MakeZRotation(math.radians(scene.object_yaw_deg)),
                          p_W)


def _add_press_rig_scene(parser, plant, scene, handles):
    """Weld the object so its top face touches the dome's pole at zero rig travel."""
    spec = object_spec(scene)
    if spec is None:
        return
    handles.object_instance = add_object_model(parser, spec)
    handles.object_body = plant.GetBodyByName(spec.body_name, handles.object_instance)
    X_W_S = (_welded_pose_in_world(plant, plant.GetBodyByName("rig_base"))
             @ plant.GetFrameByName("rig_sensor").GetFixedPoseInBodyFrame())
    # Tilting the surface about y moves the touch point to polar angle |tilt| on the dome.
    R = RotationMatrix.MakeYRotation(math.radians(scene.press_tilt_deg))
    n_W = R.multiply(np.array([0.0, 0.0, 1.0]))
    p_W_top = X_W_S.translation() - geo.DOME_RADIUS * n_W
    p_W_body = p_W_top - spec.top_height * n_W
    plant.WeldFrames(plant.world_frame(), handles.object_body.body_frame(),
                     RigidTransform(R, p_W_body))



def _apply_fingertip_properties(plant, scene_graph, geometry_ids, fingertip):
    for gid in geometry_ids:
        props = ProximityProperties()
        AddCompliantHydroelasticProperties(fingertip.resolution_hint,
                                           fingertip.hydroelastic_modulus, props)
        AddContactMaterial(dissipation=fingertip.hunt_crossley_dissipation,
                           friction=CoulombFriction(fingertip.friction, fingertip.friction),
                           properties=props)
        scene_graph.AssignRole(plant.get_source_id(), gid, props, RoleAssign.kReplace)


def hydroelastic_geometry_names(scene_graph):
    """'frame/geometry' name of every collision geometry -> its kind of contact."""
    inspector = scene_graph.model_inspector()
    result = {}
    for gid in inspector.GetAllGeometryIds(Role.kProximity):
        props = inspector.GetProximityProperties(gid)
        if props.HasProperty("hydroelastic", "hydroelastic_modulus"):
            kind = "compliant hydroelastic (modulus %.3g Pa)" % props.GetProperty(
                "hydroelastic", "hydroelastic_modulus")
        elif props.HasProperty("hydroelastic", "compliance_type"):
            kind = "rigid hydroelastic"
        else:
            kind = "point contact only"
        frame = inspector.GetName(inspector.GetFrameId(gid))
        result[f"{frame}/{inspector.GetName(gid).split('::')[-1]}"] = kind
    return result
