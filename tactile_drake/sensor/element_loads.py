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
from tactile_drake.sensor.kernels import contact as contact_kernels

_FIND_OWNERS = np.zeros(0, dtype=np.int64)  # element_loads' kernel finds them


def element_loads(layout: DomeLayout, p_SQ, pressure_Pa, area_m2, n_S, f_S,
                  m_S_So) -> dict:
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
    With no pressure (sum pA == 0) all loads are zero.
    """
    p_SQ, n_S = np.asarray(p_SQ, dtype=float), np.asarray(n_S, dtype=float)
    arrays = (p_SQ, np.asarray(pressure_Pa, dtype=float), np.asarray(area_m2, dtype=float),
              n_S, np.asarray(f_S, dtype=float), np.asarray(m_S_So, dtype=float),
              layout.cos_cap, layout.u_SE_T, layout.cos_clear, layout.z_SE, layout.R_S_E)
    # The whole model in one kernel; where it defers on the owners (a sample midway
    # between two elements, or at So), numpy finds them.
    loads_E, f_S_elements, f_S_unsensed, owner, torsion_Nm, settled = \
        contact_kernels.element_loads(*arrays, _FIND_OWNERS)
    if not settled:
        loads_E, f_S_elements, f_S_unsensed, owner, torsion_Nm, _ = \
            contact_kernels.element_loads(*arrays, layout.assign_to_elements(p_SQ))
    return {"loads_E": loads_E, "f_S_elements": f_S_elements,
            "f_S_unsensed": f_S_unsensed, "element_of_sample": owner,
            "torsion_Nm": torsion_Nm}
