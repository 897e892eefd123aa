"""The paper's frame chain (seed 000 eqs. 3-10) against its own algebra and Drake."""

from pathlib import Path

import numpy as np
import pytest
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant

from tactile_drake.arm import geometry as geo
from tactile_drake.arm import frames

ARM_SDF = Path(__file__).resolve().parent.parent / "models" / "arm.sdf"


def _random_angles(rng, n):
    return rng.uniform(-np.pi, np.pi, size=(n, 5))


def test_eq3_expanded_matrix_equals_rotation_product():
    rng = np.random.default_rng(0)
    theta = rng.uniform(0, np.pi / 2, 41)
    phi = rng.uniform(-np.pi, np.pi, 41)
    dxy_E = rng.normal(size=(41, 2))
    d_S = frames.element_vectors_to_S(dxy_E, theta, phi)
    for i in range(41):
        expected = frames.R_z(phi[i]) @ frames.R_y(theta[i]) @ [*dxy_E[i], 0.0]
        np.testing.assert_allclose(d_S[i], expected, atol=1e-12)


def test_eq3_pole_element_is_the_sensor_frame():
    d_S = frames.element_vectors_to_S([[1.0, 2.0]], [0.0], [0.0])
    np.testing.assert_allclose(d_S, [[1.0, 2.0, 0.0]], atol=1e-15)


def test_eq3_displacement_is_tangent_to_the_dome():
    rng = np.random.default_rng(1)
    theta = rng.uniform(0, np.pi / 2, 20)
    phi = rng.uniform(-np.pi, np.pi, 20)
    d_S = frames.element_vectors_to_S(rng.normal(size=(20, 2)), theta, phi)
    normal_S = np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi),
                         np.cos(theta)], axis=1)
    np.testing.assert_allclose(np.sum(d_S * normal_S, axis=1), 0.0, atol=1e-12)


def test_paper_formulas_equal_the_rotation_product():
    rng = np.random.default_rng(2)
    for angles in _random_angles(rng, 200):
        np.testing.assert_allclose(frames.R_FG_S_paper(*angles), frames.R_FG_S(*angles),
                                   atol=1e-12)


def test_R_FG_S_is_a_rotation():
    R = frames.R_FG_S(*_random_angles(np.random.default_rng(3), 1)[0])
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)


@pytest.mark.parametrize("finger, pole_FG", [(1, (-1, 0, 0)), (2, (1, 0, 0))])
def test_poles_face_each_other_in_the_grasp_posture(finger, pole_FG):
    R = frames.R_FG_S(*geo.FINGER_MOUNT_ANGLES[finger], 0.0, np.pi / 2, np.pi / 2)
    np.testing.assert_allclose(R[:, 2], pole_FG, atol=1e-12)


def test_to_AG_applies_eq10():
    rng = np.random.default_rng(4)
    theta, phi = rng.uniform(0, 1.4, 41), rng.uniform(-np.pi, np.pi, 41)
    dxy_E = rng.normal(size=(41, 2))
    q, mount = rng.uniform(-1, 1, 3), geo.FINGER_MOUNT_ANGLES[2]
    R_AG_FG = frames.R_z(0.3) @ frames.R_y(1.2)
    d_AG = frames.element_displacements_to_AG(dxy_E, theta, phi, q, mount, R_AG_FG)
    d_FG = frames.element_vectors_to_S(dxy_E, theta, phi) @ frames.R_FG_S(
        *mount, *q).T
    np.testing.assert_allclose(d_AG, d_FG @ R_AG_FG.T, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(d_AG, axis=1), np.linalg.norm(dxy_E, axis=1),
                               atol=1e-12)


@pytest.fixture(scope="module")
def arm_plant():
    plant = MultibodyPlant(time_step=0.0)
    Parser(plant).AddModels(str(ARM_SDF))
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("torso"))
    plant.Finalize()
    return plant


@pytest.mark.parametrize("finger", geo.FINGER_NAMES)
def test_paper_chain_matches_drake_kinematics(arm_plant, finger):
    plant = arm_plant
    context = plant.CreateDefaultContext()
    FG = plant.GetFrameByName("FG")
    sensor = plant.GetFrameByName(geo.sensor_frame_name(finger))
    joints = [plant.GetJointByName(name) for name in geo.finger_joint_names(finger)]
    rng = np.random.default_rng(10 + finger)
    for _ in range(20):
        q = rng.uniform(-np.pi, np.pi, 3)
        for joint, angle in zip(joints, q):
            joint.set_angle(context, angle)
        R_FG_S_drake = plant.CalcRelativeTransform(context, FG, sensor).rotation().matrix()
        np.testing.assert_allclose(
            frames.R_FG_S_paper(*geo.FINGER_MOUNT_ANGLES[finger], *q), R_FG_S_drake,
            atol=1e-9)
