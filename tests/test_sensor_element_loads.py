"""Contact patch -> per-element loads: wrench balance and shear patterns."""

import numpy as np
import pytest

from tactile_drake.sensor.dome import DomeLayout, element_forces_S, wrench_S
from tactile_drake.sensor.element_loads import element_loads

LAYOUT = DomeLayout()


def blob(centre_theta_deg, centre_phi_deg, total_N=1.0, width_deg=12.0):
    """Samples of a Gaussian pressure blob on the dome: (p_SQ, p, A, n_S, c)."""
    r = LAYOUT.radius_m
    d_theta, d_phi = np.radians(0.5), np.radians(2.0)
    theta, phi = np.meshgrid(np.arange(0.25, 80.0, 0.5) * np.pi / 180,
                             np.arange(0.0, 360.0, 2.0) * np.pi / 180, indexing="ij")
    u = np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)],
                 axis=-1).reshape(-1, 3)
    area = (r * r * np.sin(theta) * d_theta * d_phi).ravel()
    t0, p0 = np.radians(centre_theta_deg), np.radians(centre_phi_deg)
    centre = np.array([np.sin(t0) * np.cos(p0), np.sin(t0) * np.sin(p0), np.cos(t0)])
    pressure = np.exp(-0.5 * (np.arccos(np.clip(u @ centre, -1, 1)) / np.radians(width_deg)) ** 2)
    pressure *= total_N / (pressure * area).sum()
    return r * u, pressure, area, u


def wrench(p_SQ, pressure, area, n_S, tangential=np.zeros(3), torsion=0.0):
    """A plant-like wrench: the pressure force plus a tangential force through the
    pressure centroid c, plus a torsion about the mean normal through c."""
    pA = pressure * area
    c = (pA[:, None] * p_SQ).sum(0) / pA.sum()
    n_bar = (pA[:, None] * n_S).sum(0)
    n_bar /= np.linalg.norm(n_bar)
    f_p = -(pA[:, None] * n_S)
    f_S = f_p.sum(0) + tangential
    m_S = np.cross(p_SQ, f_p).sum(0) + np.cross(c, tangential) + torsion * n_bar
    return f_S, m_S, c, n_bar


def test_loads_sum_to_the_plant_wrench():
    p_SQ, p, A, n_S = blob(35.0, 50.0, total_N=1.5, width_deg=25.0)
    f_S, m_S, c, n_bar = wrench(p_SQ, p, A, n_S, tangential=np.array([0.3, -0.2, 0.05]),
                                torsion=2e-4)
    out = element_loads(LAYOUT, p_SQ, p, A, n_S, f_S, m_S)
    total = out["f_S_elements"].sum(0) + out["f_S_unsensed"]
    np.testing.assert_allclose(total, f_S, rtol=1e-9, atol=1e-12 * np.linalg.norm(f_S))
    assert np.linalg.norm(out["f_S_unsensed"]) > 0.0  # the wide blob spills off the cap
    # Rebuild the per-sample force moment about n_bar through c from the loads'
    # own definition: the traction torsion matches the plant's torsion.
    m_c = m_S - np.cross(c, f_S)
    assert out["torsion_Nm"] != 0.0
    owner = out["element_of_sample"]
    pA = p * A
    z = np.where((owner >= 0)[:, None], LAYOUT.R_S_E[owner, :, 2], n_S)
    lumped = np.cross(p_SQ - c, -pA[:, None] * z).sum(0) @ n_bar
    np.testing.assert_allclose(lumped + out["torsion_Nm"], m_c @ n_bar, rtol=1e-6)
    # E-frame loads are the S-frame forces rotated, with normal = compression.
    f_E = np.einsum("nji,nj->ni", LAYOUT.R_S_E, out["f_S_elements"])
    np.testing.assert_allclose(out["loads_E"], f_E * [1, 1, -1])


def test_no_pressure_gives_zero_loads():
    p_SQ, p, A, n_S = blob(0.0, 0.0)
    out = element_loads(LAYOUT, p_SQ, 0.0 * p, A, n_S, np.zeros(3), np.zeros(3))
    assert not out["loads_E"].any()


def test_tangential_load_through_centre_gives_uniform_shear_direction():
    p_SQ, p, A, n_S = blob(0.0, 0.0, total_N=1.0, width_deg=30.0)
    tangential = np.array([0.4, 0.1, 0.0])
    f_S, m_S, _, _ = wrench(p_SQ, p, A, n_S, tangential=tangential)
    loads = element_loads(LAYOUT, p_SQ, p, A, n_S, f_S, m_S)["loads_E"]
    loaded = loads[:, 2] > 0.02 * loads[:, 2].max()
    assert loaded.sum() >= 9
    # Compare in each element's tangent plane with the load direction seen there.
    direction_E = np.einsum("nji,j->ni", LAYOUT.R_S_E, tangential)[:, :2]
    cos_angle = (loads[:, :2] * direction_E).sum(1) / (
        np.linalg.norm(loads[:, :2], axis=1) * np.linalg.norm(direction_E, axis=1))
    assert np.all(cos_angle[loaded] > np.cos(np.radians(15.0)))


def test_pure_torsion_gives_one_sense_of_rotation():
    p_SQ, p, A, n_S = blob(0.0, 0.0, total_N=1.0, width_deg=30.0)
    f_S, m_S, c, n_bar = wrench(p_SQ, p, A, n_S, torsion=5e-4)
    out = element_loads(LAYOUT, p_SQ, p, A, n_S, f_S, m_S)
    shear_S = np.einsum("nij,nj->ni", LAYOUT.R_S_E[:, :, :2], out["loads_E"][:, :2])
    sense = np.cross(LAYOUT.p_SE - c, shear_S) @ n_bar
    ring = LAYOUT.theta > 0.0
    assert np.all(sense[ring & (out["loads_E"][:, 2] > 1e-3)] > 0.0)
    np.testing.assert_allclose(out["f_S_elements"].sum(0) + out["f_S_unsensed"], f_S,
                               atol=1e-9 * np.linalg.norm(f_S))


def test_blob_at_pole_loads_the_polar_element_most():
    p_SQ, p, A, n_S = blob(0.0, 0.0)
    f_S, m_S, _, _ = wrench(p_SQ, p, A, n_S)
    loads = element_loads(LAYOUT, p_SQ, p, A, n_S, f_S, m_S)["loads_E"]
    assert np.argmax(loads[:, 2]) == 0


@pytest.mark.parametrize("phi_deg", [0.0, 45.0, 112.5, 290.0])
def test_blob_on_40deg_ring_loads_the_element_at_that_azimuth(phi_deg):
    p_SQ, p, A, n_S = blob(40.0, phi_deg, width_deg=6.0)
    f_S, m_S, _, _ = wrench(p_SQ, p, A, n_S)
    loads = element_loads(LAYOUT, p_SQ, p, A, n_S, f_S, m_S)["loads_E"]
    best = np.argmax(loads[:, 2])
    assert LAYOUT.ring_index[best] == 2
    gap = np.angle(np.exp(1j * (LAYOUT.phi[best] - np.radians(phi_deg))))
    assert abs(gap) <= np.pi / 16 + 1e-9


def test_element_loads_resolved_in_S_are_the_element_forces_on_the_dome():
    """wrench_S of the true loads in E gives back element_loads' forces in S, summed:
    the plant's force but the unsensed remainder; their moment about So is each
    element's force at its centre."""
    p, pressure, area, n_S = blob(30.0, 45.0, total_N=1.2)
    f_S, m_S, _, _ = wrench(p, pressure, area, n_S, tangential=np.array([0.2, -0.1, 0.0]))
    out = element_loads(LAYOUT, p, pressure, area, n_S, f_S, m_S)
    np.testing.assert_allclose(element_forces_S(LAYOUT, out["loads_E"]),
                               out["f_S_elements"], atol=1e-12)
    force_S, moment_S = wrench_S(LAYOUT, out["loads_E"].ravel())
    np.testing.assert_allclose(force_S + out["f_S_unsensed"], f_S, atol=1e-12)
    np.testing.assert_allclose(
        moment_S, np.cross(LAYOUT.p_SE, out["f_S_elements"]).sum(axis=0), atol=1e-15)
    # A pure press at the pole: along -z_S, and no moment about So.
    loads = np.zeros((LAYOUT.n_elements, 3))
    loads[0, 2] = 1.0
    np.testing.assert_allclose(wrench_S(LAYOUT, loads)[0], [0.0, 0.0, -1.0])
    np.testing.assert_allclose(wrench_S(LAYOUT, loads)[1], 0.0, atol=1e-15)
