"""Geometry of the hemispherical sensing dome and its rings of sensing elements.

Frames and units
----------------
* Sensor frame S: origin So at the dome centre, z_S along the pole (outward),
  x_S toward azimuth phi = 0. All lengths here are SI metres.
* Element frame E_i (seed 000, eq. 3): R_S_E = R_z(phi_i) R_y(theta_i), so
  x_E is meridional (toward increasing polar angle theta), y_E azimuthal
  (toward increasing phi), z_E the outward dome normal. The polar element
  has phi = 0, so its E frame coincides with S.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from tactile_drake.arm.frames import directions_S


def rotation_S_E(theta, phi):
    """R_S_E = R_z(phi) R_y(theta) for arrays of angles [rad] -> (..., 3, 3)."""
    theta, phi = np.broadcast_arrays(np.asarray(theta, dtype=float),
                                     np.asarray(phi, dtype=float))
    ct, st, cp, sp = np.cos(theta), np.sin(theta), np.cos(phi), np.sin(phi)
    zero = np.zeros_like(ct)
    # The product matrix of seed 000 eq. (3), row by row.
    return np.stack([np.stack([ct * cp, -sp, st * cp], axis=-1),
                     np.stack([ct * sp, cp, st * sp], axis=-1),
                     np.stack([-st, zero, ct], axis=-1)], axis=-2)


def displacement_E_to_S(dx, dy, theta, phi):
    """Seed 000 eq. (3): element centroid displacement (dx_i, dy_i) -> (dx_S, dy_S, dz_S).

    Written literally as the printed product R_z(phi_i) R_y(theta_i) [dx, dy, 0]^T.
    Broadcasts over arrays; units are those of dx, dy (the paper uses mm);
    angles in radians. Returns an array of shape broadcast(...) + (3,).
    """
    dx, dy, theta, phi = np.broadcast_arrays(*(np.asarray(v, dtype=float)
                                               for v in (dx, dy, theta, phi)))
    c, s = np.cos, np.sin
    zero, one = np.zeros_like(dx), np.ones_like(dx)
    R_z = np.stack([np.stack([c(phi), -s(phi), zero], -1),
                    np.stack([s(phi), c(phi), zero], -1),
                    np.stack([zero, zero, one], -1)], -2)
    R_y = np.stack([np.stack([c(theta), zero, s(theta)], -1),
                    np.stack([zero, one, zero], -1),
                    np.stack([-s(theta), zero, c(theta)], -1)], -2)
    d_E = np.stack([dx, dy, zero], -1)
    return np.einsum("...ij,...jk,...k->...i", R_z, R_y, d_E)


def element_forces_S(layout, forces_E):
    """(N, 3): element forces (F_x, F_y, F_z) in their frames E (F_z > 0 pressing, as
    the sensor reports them, (N, 3) or flat) as forces on the dome, resolved in S."""
    forces_E = np.asarray(forces_E, dtype=float).reshape(-1, 3)
    return np.einsum("nij,nj->ni", layout.R_S_E, forces_E * np.array([1.0, 1.0, -1.0]))


def wrench_S(layout, forces_E):
    """(force_S (3,), moment_S (3,)): the element forces on the dome in S
    (element_forces_S) summed, and their moment about So, each at its element's
    centre."""
    f_S = element_forces_S(layout, forces_E)
    return f_S.sum(axis=0), np.cross(layout.p_SE, f_S).sum(axis=0)


@dataclasses.dataclass(frozen=True)
class DomeLayout:
    """Rings of sensing elements on a hemispherical dome.

    Attributes:
        radius_m: dome radius [m] (> 0).
        ring_polar_deg: polar angle theta of each ring [deg], each in [0, 90),
            strictly increasing. A ring at 0 deg is the single polar element.
        ring_counts: number of elements in each ring (>= 1).
        ring_phase_deg: azimuth of each ring's first element [deg]; None -> all 0.
        footprint_diameter_m: diameter of one element's footprint on the dome
            surface [m]; element centres closer (great-circle arc) than this
            are rejected as overlapping.

    Derived read-only arrays (N = number of elements, ordered ring by ring,
    increasing phi within a ring): theta (N,) [rad], phi (N,) [rad],
    p_SE (N, 3) element centres on the sphere [m], R_S_E (N, 3, 3), z_SE (N, 3) the
    elements' outward normals (R_S_E[:, :, 2]),
    ring_index (N,), cap_polar_rad: polar angle beyond which the dome is not
    sensed (last ring + half the last ring spacing); assign_to_elements' constants
    u_SE (N, 3) the centres' unit directions (u_SE_T: transposed, contiguous),
    cos_cap and cos_clear (N,): a point whose direction's dot with u_SE[i] exceeds
    cos_clear[i] is nearest element i.
    """

    radius_m: float = 0.010
    ring_polar_deg: tuple = (0.0, 20.0, 40.0, 60.0)
    ring_counts: tuple = (1, 8, 16, 16)
    ring_phase_deg: tuple | None = None
    footprint_diameter_m: float = 0.002

    theta: np.ndarray = dataclasses.field(init=False, repr=False, compare=False)
    phi: np.ndarray = dataclasses.field(init=False, repr=False, compare=False)
    p_SE: np.ndarray = dataclasses.field(init=False, repr=False, compare=False)
    R_S_E: np.ndarray = dataclasses.field(init=False, repr=False, compare=False)
    ring_index: np.ndarray = dataclasses.field(init=False, repr=False, compare=False)
    z_SE: np.ndarray = dataclasses.field(init=False, repr=False, compare=False)
    cap_polar_rad: float = dataclasses.field(init=False, repr=False, compare=False)

    def __post_init__(self):
        polar = tuple(float(a) for a in self.ring_polar_deg)
        counts = tuple(int(n) for n in self.ring_counts)
        phase = (tuple(0.0 for _ in polar) if self.ring_phase_deg is None
                 else tuple(float(a) for a in self.ring_phase_deg))
        object.__setattr__(self, "ring_polar_deg", polar)
        object.__setattr__(self, "ring_counts", counts)
        object.__setattr__(self, "ring_phase_deg", phase)
        self._validate_scalars(polar, counts, phase)

        theta = np.repeat(np.radians(polar), counts)
        phi = np.concatenate([np.radians(p) + 2.0 * np.pi * np.arange(n) / n
                              for p, n in zip(phase, counts)])
        phi[theta == 0.0] = 0.0  # polar element: E coincides with S
        u_SE = directions_S(theta, phi)
        spacing = (polar[-1] - polar[-2]) if len(polar) > 1 else 0.0
        cap = np.radians(polar[-1] + 0.5 * spacing) if len(polar) > 1 else \
            np.radians(polar[-1]) + 0.5 * self.footprint_diameter_m / self.radius_m
        arrays = dict(theta=theta, phi=phi, p_SE=self.radius_m * u_SE,
                      R_S_E=rotation_S_E(theta, phi),
                      ring_index=np.repeat(np.arange(len(counts)), counts))
        for name, value in arrays.items():
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        object.__setattr__(self, "cap_polar_rad", float(cap))
        # assign_to_elements' constants (it runs per sensor sample).
        u_SE_unit = self.p_SE / self.radius_m
        u_SE_unit.setflags(write=False)
        object.__setattr__(self, "u_SE", u_SE_unit)
        u_SE_T = np.ascontiguousarray(u_SE_unit.T)
        u_SE_T.setflags(write=False)
        object.__setattr__(self, "u_SE_T", u_SE_T)
        object.__setattr__(self, "cos_cap", np.cos(self.cap_polar_rad))
        # A point within half the angle from an element to its nearest neighbour is
        # nearer it than any other (triangle inequality); the margin keeps that true
        # of the rounded dots, by more than kernels.contact._DOT_LEAD.
        angle = np.arccos(np.clip(u_SE_unit @ u_SE_unit.T, -1.0, 1.0))
        np.fill_diagonal(angle, np.inf)
        cos_clear = np.cos(0.5 * angle.min(axis=1)) + 1e-13
        cos_clear.setflags(write=False)
        object.__setattr__(self, "cos_clear", cos_clear)
        z_SE = np.ascontiguousarray(self.R_S_E[:, :, 2])
        z_SE.setflags(write=False)
        object.__setattr__(self, "z_SE", z_SE)
        self._validate_overlap(u_SE)

    def _validate_scalars(self, polar, counts, phase):
        if not self.radius_m > 0.0:
            raise ValueError(f"DomeLayout.radius_m must be > 0 m, got {self.radius_m!r}")
        if not self.footprint_diameter_m > 0.0:
            raise ValueError("DomeLayout.footprint_diameter_m must be > 0 m, got "
                             f"{self.footprint_diameter_m!r}")
        if len(polar) == 0:
            raise ValueError("DomeLayout.ring_polar_deg must list at least one ring")
        if len(counts) != len(polar) or len(phase) != len(polar):
            raise ValueError(
                "DomeLayout.ring_counts and ring_phase_deg must have one entry per ring "
                f"of ring_polar_deg ({len(polar)}), got {len(counts)} and {len(phase)}")
        if any(not 0.0 <= a < 90.0 for a in polar):
            raise ValueError("DomeLayout.ring_polar_deg must lie in [0, 90) deg, got "
                             f"{polar}")
        if any(b <= a for a, b in zip(polar, polar[1:])):
            raise ValueError("DomeLayout.ring_polar_deg must be strictly increasing, got "
                             f"{polar}")
        if any(n < 1 for n in counts):
            raise ValueError(f"DomeLayout.ring_counts must all be >= 1, got {counts}")

    def _validate_overlap(self, u_SE):
        cos_sep = np.clip(u_SE @ u_SE.T, -1.0, 1.0)
        arc = self.radius_m * np.arccos(cos_sep)
        np.fill_diagonal(arc, np.inf)
        i, j = np.unravel_index(np.argmin(arc), arc.shape)
        if arc[i, j] < self.footprint_diameter_m:
            raise ValueError(
                f"DomeLayout elements overlap: elements {i} and {j} are "
                f"{arc[i, j] * 1e3:.3f} mm apart on the dome surface, less than "
                f"footprint_diameter_m = {self.footprint_diameter_m * 1e3:.3f} mm; "
                "use fewer elements per ring, wider ring spacing or a smaller footprint")

    @property
    def n_elements(self) -> int:
        return int(self.theta.size)

    def assign_to_elements(self, p_SQ):
        """Index of the element whose centre is angularly nearest each point Q.

        Args:
            p_SQ: (M, 3) points in S [m] (any distance from So; only direction matters).
        Returns:
            (M,) int array; -1 for points whose polar angle exceeds cap_polar_rad
            (outside the sensed cap) or that sit at So.
        """
        p_SQ = np.atleast_2d(np.asarray(p_SQ, dtype=float))
        norm = np.sqrt(np.add.reduce(p_SQ * p_SQ, axis=1))  # numpy.linalg.norm's sums
        at_So = norm == 0.0
        if at_So.any():  # rare: the where and the or only then
            u = p_SQ / np.where(at_So, 1.0, norm)[:, None]
            outside = at_So | (u[:, 2] < self.cos_cap)
        else:
            u = p_SQ / norm[:, None]
            outside = u[:, 2] < self.cos_cap
        index = np.argmax(u @ self.u_SE.T, axis=1)
        index[outside] = -1
        return index


def dense_layout(n_elements: int, radius_m: float = 0.010,
                 max_polar_deg: float = 60.0) -> DomeLayout:
    """A layout with exactly ``n_elements`` (41 -> the paper's default layout).

    Rings are equally spaced in polar angle up to ``max_polar_deg``; their counts
    are proportional to sin(theta) (even arc spacing) and rounded by largest
    remainder to the requested total. The footprint is 0.7 of the smallest
    centre spacing, so the result passes the overlap check.
    """
    if n_elements == 41:
        return DomeLayout(radius_m=radius_m)
    if n_elements < 2:
        raise ValueError(f"dense_layout needs n_elements >= 2, got {n_elements}")
    # A pole plus rings spaced d_theta apart holds about pi (1 - cos max) / d_theta^2.
    cap = 1.0 - np.cos(np.radians(max_polar_deg))
    d_theta = np.sqrt(2.0 * np.pi * cap / (n_elements - 1))
    n_rings = max(1, int(round(np.radians(max_polar_deg) / d_theta)))
    polar = np.linspace(0.0, max_polar_deg, n_rings + 1)[1:]
    ideal = np.sin(np.radians(polar))
    ideal = ideal * (n_elements - 1) / ideal.sum()
    counts = np.floor(ideal).astype(int)
    counts[np.argsort(counts - ideal)[: n_elements - 1 - counts.sum()]] += 1
    counts = np.maximum(counts, 1)
    ring_arc = radius_m * np.radians(polar[0])
    along = radius_m * np.sin(np.radians(polar)) * 2.0 * np.pi / counts
    footprint = 0.7 * min(ring_arc, along.min())
    return DomeLayout(radius_m=radius_m,
                      ring_polar_deg=(0.0,) + tuple(float(p) for p in polar),
                      ring_counts=(1,) + tuple(int(n) for n in counts),
                      footprint_diameter_m=footprint)
