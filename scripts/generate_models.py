"""Generate the model files that are derived from parameters: the 11-dof arm SDF (from
tactile_drake/arm_geometry.py) and the sinusoidal wooden object's mesh (seed 002).

The outputs are committed; rerun after changing a dimension:

    python scripts/generate_models.py [--period-mm 114 --min-width-mm 10 ...]
"""

import argparse
import math
from pathlib import Path

import numpy as np
from pydrake.math import RollPitchYaw, RotationMatrix

from tactile_drake.arm import geometry as geo
from tactile_drake.experiments.sinusoid_profile import SinusoidProfile, sinusoid_obj

MODELS = Path(__file__).resolve().parent.parent / "models"


def _pose(xyz, R=np.eye(3)):
    rpy = RollPitchYaw(RotationMatrix(np.asarray(R, dtype=float))).vector()
    return " ".join(f"{v:.17g}" for v in (*xyz, *rpy))


def _R_x(a):
    return RotationMatrix.MakeXRotation(a).matrix()


def _R_y(a):
    return RotationMatrix.MakeYRotation(a).matrix()


def _box_inertia(mass, size):
    x, y, z = size
    return (mass * (y * y + z * z) / 12, mass * (x * x + z * z) / 12,
            mass * (x * x + y * y) / 12)


def _link(name, pose_relative_to, mass, box_size, box_center, color, extra=""):
    ixx, iyy, izz = _box_inertia(mass, box_size)
    size = " ".join(f"{v:.9g}" for v in box_size)
    center = _pose(box_center)
    return f"""
    <link name="{name}">
      <pose relative_to="{pose_relative_to}"/>
      <inertial>
        <pose>{center}</pose>
        <mass>{mass}</mass>
        <inertia><ixx>{ixx:.6g}</ixx><iyy>{iyy:.6g}</iyy><izz>{izz:.6g}</izz>
          <ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia>
      </inertial>
      <visual name="visual">
        <pose>{center}</pose>
        <geometry><box><size>{size}</size></box></geometry>
        <material><diffuse>{color}</diffuse></material>
      </visual>{extra}
    </link>"""


def _joint(name, parent, child, pose, axis, lower, upper, effort, kp, kd, drive=""):
    return f"""
    <joint name="{name}" type="revolute">
      <pose relative_to="{parent}">{pose}</pose>
      <parent>{parent}</parent>
      <child>{child}</child>
      <axis>
        <xyz>{axis}</xyz>
        <limit><lower>{lower:.6g}</lower><upper>{upper:.6g}</upper>
          <effort>{effort}</effort><velocity>3</velocity></limit>
        <dynamics><damping>0.0</damping></dynamics>
      </axis>
      <drake:controller_gains p="{kp}" d="{kd}"/>{drive}
    </joint>"""


FINGER_DRIVE = f"""
      <drake:rotor_inertia>{geo.FINGER_ROTOR_INERTIA}</drake:rotor_inertia>
      <drake:gear_ratio>{geo.FINGER_GEAR_RATIO}</drake:gear_ratio>"""


# The dome's proximity properties here are defaults; the station replaces them with the
# scenario's fingertip settings (modulus, dissipation, friction, mesh resolution).
DOME_COLLISION = """
      <collision name="dome">
        <pose relative_to="{frame}"/>
        <geometry><sphere><radius>{r}</radius></sphere></geometry>
        <drake:proximity_properties>
          <drake:compliant_hydroelastic/>
          <drake:hydroelastic_modulus>1.0e6</drake:hydroelastic_modulus>
          <drake:mesh_resolution_hint>0.005</drake:mesh_resolution_hint>
          <drake:hunt_crossley_dissipation>5.0</drake:hunt_crossley_dissipation>
          <drake:mu_dynamic>0.8</drake:mu_dynamic>
          <drake:mu_static>0.8</drake:mu_static>
        </drake:proximity_properties>
      </collision>
      <visual name="dome_visual">
        <pose relative_to="{frame}"/>
        <geometry><sphere><radius>{r}</radius></sphere></geometry>
        <material><diffuse>0.9 0.9 0.95 0.6</diffuse></material>
      </visual>"""


def _finger(finger):
    j1, j2, j3 = geo.finger_joint_names(finger)
    phi1, phi2 = geo.FINGER_MOUNT_ANGLES[finger]
    sign = 1.0 if finger == 1 else -1.0
    bx, by, bz = geo.FINGER_BASE_IN_FG
    l1, l2, l3 = (geo.FINGER_LINK1_LENGTH, geo.FINGER_LINK2_LENGTH,
                  geo.FINGER_LINK3_LENGTH)
    link = lambda k: f"finger{finger}_link{k}"  # noqa: E731
    sensor = geo.sensor_frame_name(finger)
    w = 0.012  # finger link cross-section
    dome = DOME_COLLISION.format(frame=sensor, r=geo.DOME_RADIUS)
    return "".join([
        # theta1 about z_F1, F1 = FG R_y(phi1) R_x(phi2) (seed 000 eq. 5).
        _joint(j1, "FG", link(1), _pose((sign * bx, by, bz), _R_y(phi1) @ _R_x(phi2)),
               "0 0 1", -0.5, 0.5, 0.5, 5.0, 0.05, FINGER_DRIVE),
        _link(link(1), j1, 0.02, (w, w, l1), (0, 0, l1 / 2), "0.3 0.3 0.35 1"),
        # theta2 frame: R_F2_F3 = R_x(90 deg) R_z(theta2) (eq. 6); links run along x.
        _joint(j2, link(1), link(2), _pose((0, 0, l1), _R_x(math.pi / 2)),
               "0 0 1", math.radians(20), math.radians(160), 0.5, 5.0, 0.05, FINGER_DRIVE),
        _link(link(2), j2, 0.03, (l2, w, w), (l2 / 2, 0, 0), "0.35 0.35 0.4 1"),
        # theta3 parallel to theta2 (eq. 7).
        _joint(j3, link(2), link(3), _pose((l2, 0, 0)), "0 0 1",
               math.radians(-10), math.radians(160), 0.5, 5.0, 0.05, FINGER_DRIVE),
        _link(link(3), j3, 0.02, (l3 - geo.DOME_RADIUS, w, w),
              ((l3 - geo.DOME_RADIUS) / 2, 0, 0), "0.3 0.3 0.35 1", extra=dome),
        # S at the dome centre: R_F4_S = R_F4_F5 R_F5_S (eqs. 8-9) = R_y(90 deg).
        f"""
    <frame name="{sensor}" attached_to="{link(3)}">
      <pose relative_to="{link(3)}">{_pose((l3, 0, 0), _R_y(math.pi / 2))}</pose>
    </frame>""",
    ])


def arm_sdf():
    L1, L2 = geo.UPPER_ARM_LENGTH, geo.FOREARM_LENGTH
    half_pi = math.pi / 2
    parts = [
        _link("torso", "__model__", 5.0, (0.12, 0.2, 0.3), (0, -0.12, 0.0),
              "0.6 0.6 0.65 1"),
        f"""
    <frame name="AG" attached_to="torso">
      <pose relative_to="torso">{_pose((0, 0, 0), geo.R_TORSO_AG)}</pose>
    </frame>""",
        _joint("shoulder_yaw", "torso", "shoulder_link", _pose((0, 0, 0)), "0 0 1",
               -half_pi, half_pi, 40.0, 4000.0, 40.0),
        _link("shoulder_link", "shoulder_yaw", 0.5, (0.06, 0.06, 0.06), (0, 0, 0),
              "0.2 0.3 0.6 1"),
        _joint("shoulder_pitch", "shoulder_link", "upper_arm", _pose((0, 0, 0)),
               "0 -1 0", -half_pi, math.pi * 0.75, 40.0, 4000.0, 40.0),
        _link("upper_arm", "shoulder_pitch", 0.8, (0.05, 0.05, L1), (0, 0, -L1 / 2),
              "0.2 0.3 0.6 1"),
        _joint("elbow", "upper_arm", "forearm", _pose((0, 0, -L1)), "0 -1 0",
               -0.1, math.pi * 0.9, 30.0, 3000.0, 30.0),
        _link("forearm", "elbow", 0.6, (0.045, 0.045, L2), (0, 0, -L2 / 2),
              "0.2 0.3 0.6 1"),
        _joint("wrist_pitch", "forearm", "wrist_link", _pose((0, 0, -L2)), "0 -1 0",
               -math.pi * 0.9, math.pi * 0.9, 10.0, 1000.0, 10.0),
        _link("wrist_link", "wrist_pitch", 0.1, (0.04, 0.04, 0.02), (0, 0, 0),
              "0.3 0.3 0.3 1"),
        _joint("wrist_roll", "wrist_link", "hand", _pose((0, 0, 0)), "0 0 1",
               -math.pi, math.pi, 10.0, 1000.0, 10.0),
        _link("hand", "wrist_roll", 0.3, (0.16, 0.04, 0.045), (0, 0, -0.0325),
              "0.25 0.25 0.3 1"),
        # FG: z_FG along the fingers, away from the wrist.
        f"""
    <frame name="FG" attached_to="hand">
      <pose relative_to="hand">{_pose((0, 0, -geo.WRIST_TO_FG), _R_x(math.pi))}</pose>
    </frame>""",
        _finger(1),
        _finger(2),
    ]
    return _sdf("arm", parts)


def _prismatic(name, parent, child, axis, kd):
    return f"""
    <joint name="{name}" type="prismatic">
      <pose relative_to="{parent}"/>
      <parent>{parent}</parent>
      <child>{child}</child>
      <axis>
        <xyz>{axis}</xyz>
        <limit><lower>-0.05</lower><upper>0.05</upper><effort>20</effort></limit>
        <dynamics><damping>{kd}</damping></dynamics>
      </axis>
    </joint>"""


def press_rig_sdf():
    """A fingertip dome on an x-y-z-twist carriage driven by joint forces: the bench on
    which the sensor and the contact model are tested against commanded loads. The
    sensor frame's pole points down (-z of the rig)."""
    r = geo.DOME_RADIUS
    links = ["rig_carriage_x", "rig_carriage_y", "rig_carriage_z", "rig_dome"]
    parts = ["""
    <link name="rig_base"/>"""]
    parent = "rig_base"
    for name, joint, axis in zip(links[:3], ("rig_x", "rig_y", "rig_z"),
                                 ("1 0 0", "0 1 0", "0 0 1")):
        parts.append(_prismatic(joint, parent, name, axis, kd=20.0))
        parts.append(_link(name, joint, 0.001, (0.01, 0.01, 0.01), (0, 0, 0),
                           "0.4 0.4 0.4 1"))
        parent = name
    parts.append(f"""
    <joint name="rig_twist" type="revolute">
      <pose relative_to="{parent}"/>
      <parent>{parent}</parent>
      <child>rig_dome</child>
      <axis>
        <xyz>0 0 1</xyz>
        <limit><lower>-0.5</lower><upper>0.5</upper><effort>1</effort></limit>
        <dynamics><damping>0.02</damping></dynamics>
      </axis>
    </joint>""")
    dome = DOME_COLLISION.format(frame="rig_sensor", r=r)
    parts.append(_link("rig_dome", "rig_twist", 0.001, (0.01, 0.01, 0.01),
                       (0, 0, 2 * r), "0.3 0.3 0.35 1", extra=dome))
    parts.append(f"""
    <frame name="rig_sensor" attached_to="rig_dome">
      <pose relative_to="rig_dome">{_pose((0, 0, 0), _R_x(math.pi))}</pose>
    </frame>""")
    return _sdf("press_rig", parts)


def _sdf(model_name, parts):
    return f"""<?xml version="1.0"?>
<!-- Generated by scripts/generate_models.py from tactile_drake/arm_geometry.py. -->
<sdf version="1.9" xmlns:drake="http://drake.mit.edu">
  <model name="{model_name}">{''.join(parts)}
  </model>
</sdf>
"""


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    defaults = SinusoidProfile()
    parser.add_argument("--length-mm", type=float, default=defaults.length * 1e3)
    parser.add_argument("--min-width-mm", type=float, default=defaults.min_width * 1e3)
    parser.add_argument("--max-width-mm", type=float, default=defaults.max_width * 1e3)
    parser.add_argument("--periods", type=float, default=defaults.periods)
    parser.add_argument("--thickness-mm", type=float, default=30.0)
    parser.add_argument("--out", type=Path, default=MODELS)
    args = parser.parse_args()
    profile = SinusoidProfile(length=args.length_mm / 1000, min_width=args.min_width_mm / 1000,
                              max_width=args.max_width_mm / 1000, periods=args.periods)
    (args.out / "arm.sdf").write_text(arm_sdf())
    (args.out / "press_rig.sdf").write_text(press_rig_sdf())
    (args.out / "objects" / "sinusoid_object.obj").write_text(
        sinusoid_obj(profile, args.thickness_mm * 1e-3))
    print(f"wrote arm.sdf, press_rig.sdf and {args.out / 'objects' / 'sinusoid_object.obj'}")


if __name__ == "__main__":
    main()
