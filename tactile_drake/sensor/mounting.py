"""Where a tactile sensor sits on a plant: its dome geometry, found on a body and checked
before the sensor is built, each problem one sentence (SensorSetupError), so that a
sensor that could only read 0 N, or the wrong force, is refused instead.

The dome is a proximity geometry on that body, compliant hydroelastic, and a sphere or a
hemisphere (a mesh whose convex hull lies within the sphere, on the pole's side of its
centre plane, reaching the pole) of the configured radius, within RADIUS_TOLERANCE; the
sensor frame S sits at its centre (within CENTRE_TOLERANCE of the radius) with z_S along
the configured pole (within POLE_TOLERANCE_DEG); the plant's contact model is
hydroelastic, and every geometry that can touch the dome is hydroelastic too (a pair
without a hydroelastic partner falls back to point contact, which carries no pressure
field).
"""

import numpy as np
from pydrake.geometry import Convex, Mesh, Role, Sphere
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import ContactModel

from tactile_drake.errors import SensorSetupError

DOME_GEOMETRY_NAME = "dome"
RADIUS_TOLERANCE = 1e-3  # relative
CENTRE_TOLERANCE = 0.01  # of the radius: 0.1 mm on the 10 mm dome
POLE_TOLERANCE_DEG = 1.0


def _name(inspector, geometry_id):
    return inspector.GetName(geometry_id)


def find_dome_geometry(plant, inspector, body):
    """The body's collision geometry that is the dome: its only one, else the one named
    'dome', else its only sphere."""
    ids = plant.GetCollisionGeometriesForBody(body)
    if not ids:
        raise SensorSetupError(f"body '{body.name()}' has no collision geometry: the "
                               "sensor needs its compliant hydroelastic dome there")
    if len(ids) == 1:
        return ids[0]
    for candidates in ([g for g in ids
                        if _name(inspector, g).split("::")[-1] == DOME_GEOMETRY_NAME],
                       [g for g in ids if isinstance(inspector.GetShape(g), Sphere)]):
        if len(candidates) == 1:
            return candidates[0]
    names = ", ".join(f"'{_name(inspector, g)}'" for g in ids)
    raise SensorSetupError(
        f"body '{body.name()}' has {len(ids)} collision geometries ({names}) and none is "
        f"its only sphere or named '{DOME_GEOMETRY_NAME}': pass dome_geometry_id")


def check_dome(plant, inspector, body, geometry_id, radius_m, pole_G):
    """X_BG, the dome geometry's pose in the body, once the geometry is checked."""
    try:
        frame_id = inspector.GetFrameId(geometry_id)
    except RuntimeError:
        raise SensorSetupError(f"geometry id {geometry_id} is not a geometry of this "
                               "scene graph") from None
    name = _name(inspector, geometry_id)
    if frame_id != plant.GetBodyFrameIdOrThrow(body.index()):
        raise SensorSetupError(f"geometry '{name}' is on frame "
                               f"'{inspector.GetName(frame_id)}', not on body "
                               f"'{body.name()}'")
    where = f"the dome geometry '{name}' on body '{body.name()}'"
    props = inspector.GetProximityProperties(geometry_id)
    if props is None:
        raise SensorSetupError(f"{where} has no proximity role: the sensor reads the "
                               "contact of a collision geometry")
    if not props.HasProperty("hydroelastic", "compliance_type"):
        raise SensorSetupError(
            f"{where} has no hydroelastic properties, so its contacts are point contacts "
            "that the sensor would read as 0 N: give it compliant hydroelastic properties "
            "(drake:compliant_hydroelastic, or AddCompliantHydroelasticProperties)")
    if not props.HasProperty("hydroelastic", "hydroelastic_modulus"):
        raise SensorSetupError(
            f"{where} is rigid hydroelastic: the sensor's dome must be compliant "
            "(drake:compliant_hydroelastic with a hydroelastic modulus)")
    _check_shape(inspector.GetShape(geometry_id), where, radius_m, pole_G)
    return inspector.GetPoseInFrame(geometry_id)


def _check_shape(shape, where, radius_m, pole_G):
    configured = f"the sensor is configured for {radius_m * 1e3:g} mm " \
                 "(SensorConfig.dome_radius_m)"
    if isinstance(shape, Sphere):
        if abs(shape.radius() - radius_m) > RADIUS_TOLERANCE * radius_m:
            raise SensorSetupError(f"{where} is a sphere of radius "
                                   f"{shape.radius() * 1e3:g} mm, but {configured}")
        return
    if not isinstance(shape, (Mesh, Convex)):
        raise SensorSetupError(f"{where} is a {type(shape).__name__}, not a sphere or "
                               "a hemisphere")
    hull = shape.GetConvexHull()
    p_GV = np.array([hull.vertex(i) for i in range(hull.num_vertices())])
    reach, height = np.linalg.norm(p_GV, axis=1).max(), p_GV @ pole_G
    tolerance = RADIUS_TOLERANCE * radius_m
    if not (height.min() >= -tolerance and abs(reach - radius_m) <= tolerance
            and height.max() >= radius_m - tolerance):
        raise SensorSetupError(
            f"{where} is not a hemisphere about its frame's origin bulging toward the "
            f"pole {np.round(pole_G, 3).tolist()} (SensorConfig.pole_direction_G), with "
            f"{configured}: its hull reaches {reach * 1e3:.3g} mm from the origin, from "
            f"{height.min() * 1e3:.3g} to {height.max() * 1e3:.3g} mm along the pole")


def default_X_BS(X_BG, pole_G):
    """S at the dome's centre with z_S along the pole."""
    if np.array_equal(pole_G, [0.0, 0.0, 1.0]):
        return X_BG
    return X_BG @ RigidTransform(RotationMatrix.MakeFromOneVector(pole_G, 2),
                                 np.zeros(3))


def check_sensor_frame(X_BS, X_BG, pole_G, radius_m, body_name):
    """S at the dome's centre, z_S along the pole (pole_G, in the dome's frame G)."""
    X_GS = X_BG.inverse() @ X_BS
    offset = np.linalg.norm(X_GS.translation())
    if offset > CENTRE_TOLERANCE * radius_m:
        raise SensorSetupError(
            f"the sensor frame S is {offset * 1e3:.3g} mm from the centre of the dome on "
            f"body '{body_name}' (at most {CENTRE_TOLERANCE * radius_m * 1e3:.3g} mm): "
            "put S's origin at the dome's centre")
    z_S_G = X_GS.rotation().matrix()[:, 2]
    angle = np.degrees(np.arccos(np.clip(z_S_G @ pole_G, -1.0, 1.0)))
    if angle > POLE_TOLERANCE_DEG:
        raise SensorSetupError(
            f"the sensor frame S's z axis is {angle:.3g} deg from the pole of the dome on "
            f"body '{body_name}' (SensorConfig.pole_direction_G = "
            f"{np.round(pole_G, 3).tolist()} in the dome geometry's frame): z_S must "
            "point along the pole, where the sensing elements are")


def check_contact_model(plant, inspector, geometry_id, body_name):
    """The dome's contacts are hydroelastic: the plant's model, and every geometry that
    can touch the dome."""
    if plant.get_contact_model() == ContactModel.kPoint:
        raise SensorSetupError(
            "the plant's contact model is point contact, so the dome's contacts carry no "
            "pressure field and the sensor would read 0 N: use 'hydroelastic_with_fallback'"
            " or 'hydroelastic' (MultibodyPlantConfig.contact_model)")
    for other in inspector.GetAllGeometryIds(Role.kProximity):
        if other == geometry_id or inspector.CollisionFiltered(geometry_id, other):
            continue
        if not inspector.GetProximityProperties(other).HasProperty("hydroelastic",
                                                                   "compliance_type"):
            raise SensorSetupError(
                f"geometry '{_name(inspector, other)}' can touch the dome on body "
                f"'{body_name}' but has no hydroelastic properties: their contact would be "
                "point contact, which the sensor reads as 0 N; give it hydroelastic "
                "properties or filter its collisions with the dome")
