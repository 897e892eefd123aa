import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from tactile_drake.arm import geometry as geo
from tactile_drake.sensor.contact_sampling import (_barycentric_grid, fan_triangles,
                                                   sample_dome_contact)
from tactile_drake.station.builder import MakeStation
from tactile_drake.station.config import press_rig_config


def _pressed(actuation, object_name="wood_block", hint=None, representation=None):
    config = press_rig_config(object_name)
    if hint is not None:
        config.fingertip.resolution_hint = hint
    if representation is not None:
        config.plant_config.contact_surface_representation = representation
    diagram, station = MakeStation(config)
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    diagram.GetInputPort("press_rig.actuation").FixValue(context, actuation)
    simulator.AdvanceTo(0.6)
    plant_context = station.plant.GetMyContextFromRoot(context)
    results = station.plant.get_contact_results_output_port().Eval(plant_context)
    X_WS = station.sensor_frames["rig_sensor"].CalcPoseInWorld(plant_context)
    return sample_dome_contact(results, station.dome_geometry_ids["rig_sensor"], X_WS)


def test_barycentric_grid_tiles_the_triangle():
    for level in (1, 2, 3, 4):
        b = _barycentric_grid(level)
        assert b.shape == (level * level, 3)
        assert np.allclose(b.sum(axis=1), 1.0)
        assert np.all(b > 0)
        # Equal-area sub-triangles: their centroids average to the triangle's centroid.
        assert np.allclose(b.mean(axis=0), 1 / 3)


def test_fan_triangles_fans_each_polygon_about_its_vertex_mean():
    # A unit square (field = x) and a triangle (field = 3), sharing vertices 1 and 2.
    table = np.array([[0.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 1.0], [1.0, 1.0, 0.0, 1.0],
                      [0.0, 1.0, 0.0, 0.0], [2.0, 0.5, 0.0, 3.0]])
    A, B, C = fan_triangles([4, 0, 1, 2, 3, 3, 1, 4, 2], table)
    assert np.array_equal(A, table[[0, 1, 2, 3, 1, 4, 2]])
    assert np.array_equal(B, table[[1, 2, 3, 0, 4, 2, 1]])
    square, triangle = table[:4].mean(axis=0), table[[1, 4, 2]].mean(axis=0)
    assert np.allclose(C, [square] * 4 + [triangle] * 3)
    assert np.allclose(C[0], [0.5, 0.5, 0.0, 0.5])


@pytest.mark.parametrize("hint, representation",
                         [(0.005, None), (0.002, None), (0.005, "triangle")])
def test_sampled_pressure_matches_the_plant_normal_force(hint, representation):
    s = _pressed([0.0, 0.0, -1.0, 0.0], hint=hint, representation=representation)
    assert s.num_faces > 0
    # The pressure samples lie on the dome, near its surface, under the pole (z_S down).
    r = np.linalg.norm(s.p_SQ, axis=1)
    assert np.all(r < geo.DOME_RADIUS + 1e-4) and np.all(r > 0.8 * geo.DOME_RADIUS)
    assert np.all(s.p_SQ[:, 2] > 0.8 * geo.DOME_RADIUS)
    # The pressed dome's load: −∫ p n dA equals the plant's force on the dome.
    f_from_pressure = -(s.pressure * s.area) @ s.n_S
    assert np.allclose(f_from_pressure, s.f_S, atol=1e-3 * np.linalg.norm(s.f_S))
    load = s.pressure * s.area
    c_S = load @ s.p_SQ / load.sum()
    assert np.linalg.norm(c_S[:2]) < 1e-4


def test_shear_and_torsion_appear_in_the_wrench():
    s = _pressed([0.2, 0.0, -1.0, 0.0005])
    normal = -(s.pressure * s.area) @ s.n_S
    tangential = s.f_S - normal
    assert np.linalg.norm(tangential) > 0.1  # friction resists the 0.2 N push
    n_hat = normal / np.linalg.norm(normal)
    load = s.pressure * s.area
    c_S = load @ s.p_SQ / load.sum()
    m_about_c = s.m_S_So - np.cross(c_S, s.f_S)
    assert abs(m_about_c @ n_hat) > 1e-4  # the twist shows as a torsional moment


def test_no_contact_gives_no_samples():
    s = _pressed([0.0, 0.0, 1.0, 0.0])  # pulled away from the block
    assert s.num_faces == 0 and len(s.pressure) == 0
    assert np.all(s.f_S == 0)
