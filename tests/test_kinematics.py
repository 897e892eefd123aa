import numpy as np
import pytest
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant

from tactile_drake.arm import geometry as geo
from tactile_drake.arm.kinematics import (R_AG_FG_GRASP, UnreachableError, arm_ik, finger_ik,
                                      joint_targets)
from tactile_drake.station.model_package import make_parser

# Seed 000 Table 1, fingertip positions in AG (mm).
TABLE_1_MM = {"initial": (180, 250, -100), "A": (185, 250, -165),
              "grasping": (220, 250, -200), "B": (180, 250, -100),
              "contact": (200, 250, -100), "C": (230, 250, -100)}


@pytest.fixture(scope="module")
def arm_plant():
    plant = MultibodyPlant(0.0)
    parser = make_parser(plant)
    parser.AddModels(url="package://tactile_drake/arm.sdf")
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("torso"),
                     RigidTransform([0, 0, 0.24]))
    plant.Finalize()
    return plant


def _set_joints(plant, context, q):
    for name, value in zip(geo.ALL_JOINTS, q):
        plant.GetJointByName(name).set_angle(context, value)


def test_arm_has_eleven_joints(arm_plant):
    assert arm_plant.num_positions() == 11
    assert arm_plant.num_actuators() == 11
    names = {arm_plant.get_joint(j).name() for j in arm_plant.GetJointIndices(
        arm_plant.GetModelInstanceByName("arm")) if arm_plant.get_joint(j).num_positions()}
    assert names == set(geo.ALL_JOINTS)


@pytest.mark.parametrize("name", TABLE_1_MM)
def test_table_1_points_reached_within_0_1_mm(arm_plant, name):
    p_AG = np.array(TABLE_1_MM[name]) * 1e-3
    q = joint_targets(p_AG, 0.035, 0.035)
    context = arm_plant.CreateDefaultContext()
    _set_joints(arm_plant, context, q)
    X_AG_FG = arm_plant.CalcRelativeTransform(context, arm_plant.GetFrameByName("AG"),
                                              arm_plant.GetFrameByName("FG"))
    assert np.linalg.norm(X_AG_FG.translation() - p_AG) < 1e-4
    assert np.allclose(X_AG_FG.rotation().matrix(), R_AG_FG_GRASP, atol=1e-9)
    lower = arm_plant.GetPositionLowerLimits()
    upper = arm_plant.GetPositionUpperLimits()
    q_plant = arm_plant.GetPositions(context)
    assert np.all(q_plant >= lower) and np.all(q_plant <= upper)


@pytest.mark.parametrize("half_width", [0.012, 0.025, 0.035, 0.045])
def test_finger_ik_puts_dome_centres_on_the_x_fg_axis(arm_plant, half_width):
    context = arm_plant.CreateDefaultContext()
    q = joint_targets(np.array(TABLE_1_MM["A"]) * 1e-3, half_width, half_width)
    _set_joints(arm_plant, context, q)
    FG = arm_plant.GetFrameByName("FG")
    for finger, sign in ((1, 1.0), (2, -1.0)):
        S = arm_plant.GetFrameByName(geo.sensor_frame_name(finger))
        p_FG_S = arm_plant.CalcRelativeTransform(context, FG, S).translation()
        assert np.allclose(p_FG_S, [sign * half_width, 0, 0], atol=1e-9)


def test_grasp_posture_poles_face_each_other(arm_plant):
    context = arm_plant.CreateDefaultContext()
    _set_joints(arm_plant, context, joint_targets(np.array([0.22, 0.25, -0.2]), 0.035, 0.035))
    FG = arm_plant.GetFrameByName("FG")
    z_1 = arm_plant.CalcRelativeTransform(context, FG, arm_plant.GetFrameByName(
        "finger1_sensor")).rotation().matrix()[:, 2]
    assert np.allclose(z_1, [-1, 0, 0], atol=1e-9)


def test_unreachable_targets_are_named():
    with pytest.raises(UnreachableError, match="point Z.*out of the arm's reach"):
        arm_ik(np.array([0.9, 0.25, -0.1]), what="point Z")
    with pytest.raises(UnreachableError, match="half width"):
        finger_ik(0.2)
    with pytest.raises(UnreachableError, match="z_FG along x_AG"):
        arm_ik(np.array([0.2, 0.25, -0.1]), np.eye(3))
