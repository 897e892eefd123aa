"""Contact on the dome -> true load on each sensing element (ground truth).

Inputs are plain arrays in the sensor frame S (origin So at the dome centre, z_S
the pole), SI units: samples Q of the contact surface (e.g. the centroids of
Drake's hydroelastic contact-surface faces) with their pressure p [Pa], area
A [m^2] and unit normal n_S pointing OUT of the dome (from the dome into the
object; the object pushes the dome along -n), plus the plant's total contact
force on the dome f_S [N] and its moment about So, m_S_So [N m].

Model
-----
* Normal: each sample is assigned to the angularly nearest element (its cell of
  the dome); the pressure of that cell presses the element along its own inward
  normal: f_normal_i = -sum_{Q in cell i} p A z_Ei.
* Shear: pydrake exposes no per-point traction, so a pressure-weighted traction
  field reproduces the patch wrench:
      t(Q) = p(Q) a + p(Q) k (n_bar x (Q - c))   [Pa],
  c the pressure centroid (sum pA Q / sum pA), n_bar the pA-weighted mean
  normal. a = (f_S - f_pressure) / sum(pA) carries the part of the plant's force
  the lumped pressure does not (friction, chiefly); the k-term has zero net force
  and zero moment about c except about n_bar, and k makes the torsional moment
  about the axis n_bar through c equal the plant's.
* Element force (in S): f_Si = f_normal_i + sum_{Q in cell i} A t(Q). These
  sum, with the force on samples outside the sensed cap (the unsensed
  remainder), to f_S to rounding error.
* In E: loads_E_i = R_E_S f_Si re-signed as (shear_x, shear_y, normal) with
  normal = -f_Si . z_Ei > 0 when pressed. The normal is sum pA of the cell plus
  the part of the traction along z_Ei (on a curved dome a tangential push also
  compresses the elements it leans on).
"""

from __future__ import annotations

import numpy as np

from tactile_drake.sensor.dome import DomeLayout
from tactile_drake.sensor.kernels import element_forces, nearest_elements, patch_moments
from tactile_drake.sensor.vectors import cross


def element_loads(layout: DomeLayout, p_SQ, pressure_Pa, area_m2, n_S, f_S,
                  m_S_So, compiled=True) -> dict:
    """True per-element loads from a sampled contact patch.

    Args:
        layout: dome layout (N elements).
        p_SQ: (M, 3) sample positions in S [m].
        pressure_Pa: (M,) contact pressure at each sample [Pa] (>= 0).
        area_m2: (M,) area represented by each sample [m^2].
        n_S: (M, 3) unit contact normals, pointing out of the dome.
        f_S: (3,) plant's total contact force on the dome, in S [N].
        m_S_So: (3,) plant's contact moment on the dome about So, in S [N m].
    Returns dict with
        "loads_E": (N, 3) (shear_x, shear_y, normal) in each element frame [N];
        "f_S_elements": (N, 3) force on each element in S [N];
        "f_S_unsensed": (3,) force on samples outside the sensed cap [N];
        "element_of_sample": (M,) element index of each sample (-1 outside the cap);
        "torsion_Nm": torsional moment about n_bar through c that the traction
            field carries (equals the plant's) [N m].
    With no pressure (sum pA == 0) all loads are zero. `compiled`: through the
    kernels (nearest_elements, patch_moments, element_forces), else numpy; the same
    numbers.
    """
    p_SQ = np.atleast_2d(np.asarray(p_SQ, dtype=float))
    pA = np.asarray(pressure_Pa, dtype=float) * np.asarray(area_m2, dtype=float)
    n_S = np.atleast_2d(np.asarray(n_S, dtype=float))
    f_S = np.asarray(f_S, dtype=float)
    m_S_So = np.asarray(m_S_So, dtype=float)
    n = layout.n_elements
    total = pA.sum()
    if not total > 0.0:
        owner = (layout.assign_to_elements(p_SQ) if len(p_SQ)
                 else np.zeros(0, dtype=np.int64))  # no contact: the common case
        return {"loads_E": np.zeros((n, 3)), "f_S_elements": np.zeros((n, 3)),
                "f_S_unsensed": np.zeros(3), "element_of_sample": owner,
                "torsion_Nm": 0.0}

    if compiled:
        return _element_loads_compiled(layout, p_SQ, pA, n_S, f_S, m_S_So)
    owner = layout.assign_to_elements(p_SQ)
    # Lumped pressure: along the owning element's inward normal, or the sample's
    # own normal outside the cap.
    sensed = owner >= 0
    every = sensed.all()
    z_S = np.take(layout.z_SE, owner, axis=0)
    if not every:
        z_S = np.where(sensed[:, None], z_S, n_S)
    pA_Q = pA[:, None]
    f_pressure_SQ = -pA_Q * z_S

    c = (pA_Q * p_SQ).sum(axis=0) / total
    n_bar = (pA_Q * n_S).sum(axis=0)
    n_bar /= np.sqrt(n_bar.dot(n_bar))  # numpy.linalg.norm's operations
    r = p_SQ - c
    a = (f_S - f_pressure_SQ.sum(axis=0)) / total
    # Torsion about n_bar through c: the plant's minus the lumped pressure's
    # (the a-term has no moment about c since c is the pA-centroid).
    m_S_c = m_S_So - cross(c, f_S)
    torsion = n_bar @ (m_S_c - cross(r, f_pressure_SQ).sum(axis=0))
    r_perp = r - np.outer(r @ n_bar, n_bar)
    polar_moment = (pA * (r_perp * r_perp).sum(axis=1)).sum()
    k = torsion / polar_moment if polar_moment > 0.0 else 0.0
    f_SQ = f_pressure_SQ + pA_Q * (a + k * cross(n_bar, r))

    # Per-element sums in sample order (bincount is np.add.at's order, and faster),
    # the three components in one bincount over bins 3 i + component.
    owner_sensed = owner if every else owner[sensed]
    f_sensed = f_SQ if every else f_SQ[sensed]
    bins = (3 * owner_sensed)[:, None] + np.arange(3)
    f_S_elements = np.bincount(bins.ravel(), f_sensed.ravel(), minlength=3 * n
                               ).reshape(n, 3)
    loads_E = np.einsum("nji,nj->ni", layout.R_S_E, f_S_elements)
    np.negative(loads_E[:, 2], out=loads_E[:, 2])  # normal > 0 when pressed
    f_S_unsensed = np.zeros(3) if every else f_SQ[~sensed].sum(axis=0)
    return {"loads_E": loads_E, "f_S_elements": f_S_elements,
            "f_S_unsensed": f_S_unsensed, "element_of_sample": owner,
            "torsion_Nm": float(k * polar_moment)}


def _element_loads_compiled(layout, p_SQ, pA, n_S, f_S, m_S_So):
    """element_loads' model in kernels; r @ n_bar stays in numpy (BLAS rounds it its
    own way)."""
    owner, settled = nearest_elements(p_SQ, layout.cos_cap, layout.u_SE_T)
    if not settled:
        owner = layout.assign_to_elements(p_SQ)
    f_pressure, r, n_bar, a, torsion, _ = patch_moments(p_SQ, pA, n_S, owner, layout.z_SE,
                                                        f_S, m_S_So)
    loads_E, f_S_elements, f_S_unsensed, torsion_Nm = element_forces(
        pA, owner, f_pressure, r, r @ n_bar, n_bar, a, torsion, layout.R_S_E)
    return {"loads_E": loads_E, "f_S_elements": f_S_elements,
            "f_S_unsensed": f_S_unsensed, "element_of_sample": owner,
            "torsion_Nm": torsion_Nm}
