"""Static camera model of the fibre scope + CCD: parameters and per-element windows.

The CCD looks at the dome along z_S; the dome is projected orthographically onto
the image plane, which is the x_S-y_S plane. Image column index increases with
x_S and row index with y_S (so ``imshow(image, origin="lower")`` shows the dome
as seen from outside, looking down -z_S). Image-plane and element-plane lengths
are in millimetres, the paper's unit for centroid displacement; forces in N;
grey values in 8-bit grey levels.

Each element owns a fixed window: the pixels whose centres, un-projected to the
element's tangent plane, lie within ``window_radius_mm`` of the element's rest
position (an ellipse on the image, foreshortened by cos(theta) along the
meridian). Every spot in the parameters' range lies inside it.
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np

from tactile_drake.sensor.dome import DomeLayout

SPOT_REACH_EDGES = 3.0

RADIUS_STEPS = 256


@dataclasses.dataclass(frozen=True)
class OpticsParams:
    """Camera, spot and feeler-material parameters (all saved with a calibration).

    Attributes:
        image_size_px: image is image_size_px x image_size_px pixels.
        fov_mm: side of the square field of view on the x_S-y_S plane [mm],
            centred on the pole.
        background_level: grey level of the unloaded image (the static reference
            frame), an integer.
        read_noise_sigma: std of Gaussian read noise [grey levels]; 0 -> noiseless.
        spot_brightness: grey levels above background inside a lit area in full
            optical contact (b_max).
        spot_radius_max_mm: radius of the fully collapsed feelers' lit area [mm].
        collapse_force_N: force scale of the conical-feeler collapse law (half
            the area growth beyond the tip caps is reached at this load) [N].
        spot_edge_mm: std s of the Gaussian blur of the spot's rim, referred to
            the element plane [mm] (the rim collapses progressively, and the
            fibre scope blurs). The image foreshortens it by cos(theta) along the
            meridian; keep s cos(theta) >~ 0.45 px, or the pixel grid aliases:
            G varies with the spot's sub-pixel position (a normal-force error)
            and the centroid locks to the grid (a 6 um shift no longer moves it
            ~6 um). Larger s costs centroid noise.
        spot_tip_radius_mm: radius of the feeler tips' end caps [mm], the area
            lit from first touch on (rho_tip <= spot_radius_max_mm).
        contact_force_N: force scale F_b over which the tip caps come into full
            optical contact (brightness b_max (1 - exp(-F_z / F_b))) [N].
        shear_u_max_mm: asymptotic feeler-tip displacement under shear [mm].
        shear_force_scale_N: force scale of the stiffening shear law [N].
        pixel_threshold: noise margin above background [grey levels]; the
            increment dg of eq. (5) counts only grey values above
            background + pixel_threshold.
        detection_threshold: an element is loaded when its G >= this
            [grey level * mm^2]; below it the element reports zero. The default
            (half the G of a tip cap in full optical contact) is reached at
            ~0.72 mN (every sample detects from 0.8 mN): the detection limit.
            Any spot that bright has a per-sample displacement noise <= ~0.85 um
            std and < 3 um max (one image, constant load), so a detected
            element never fakes a 4 um slip; the force it misses below the
            limit is < 0.8 mN.
    """

    image_size_px: int = 200
    fov_mm: float = 20.0
    background_level: int = 16
    read_noise_sigma: float = 0.5
    spot_brightness: float = 230.0
    spot_radius_max_mm: float = 0.55
    collapse_force_N: float = 0.5
    spot_edge_mm: float = 0.09
    spot_tip_radius_mm: float = 0.3
    contact_force_N: float = 0.001
    shear_u_max_mm: float = 0.15
    # 0.5 N: 0.3 µm of centroid shift per mN of shear at light load, so a 10 g box's
    # weight, spread over the patch, shows as slip when it comes onto the fingers.
    shear_force_scale_N: float = 0.5
    pixel_threshold: float = 3.0
    detection_threshold: float = 34.0

    def __post_init__(self):
        positive = ("image_size_px", "fov_mm", "spot_brightness", "spot_radius_max_mm",
                    "collapse_force_N", "spot_edge_mm", "spot_tip_radius_mm",
                    "contact_force_N", "shear_u_max_mm",
                    "shear_force_scale_N", "pixel_threshold", "detection_threshold")
        for name in positive:
            if not getattr(self, name) > 0:
                raise ValueError(f"OpticsParams.{name} must be > 0, got "
                                 f"{getattr(self, name)!r}")
        if self.spot_tip_radius_mm > self.spot_radius_max_mm:
            raise ValueError("OpticsParams.spot_tip_radius_mm must be <= "
                             f"spot_radius_max_mm, got {self.spot_tip_radius_mm!r} > "
                             f"{self.spot_radius_max_mm!r}")
        if self.read_noise_sigma < 0:
            raise ValueError("OpticsParams.read_noise_sigma must be >= 0, got "
                             f"{self.read_noise_sigma!r}")
        if self.background_level != int(self.background_level) or not (
                0 <= self.background_level
                and self.background_level + self.spot_brightness <= 255):
            raise ValueError("OpticsParams.background_level must be an integer grey "
                             "level with background_level + spot_brightness in [0, 255], "
                             f"got {self.background_level!r} + {self.spot_brightness!r}")

    @property
    def pixel_mm(self) -> float:
        """Pixel pitch on the image plane [mm]."""
        return self.fov_mm / self.image_size_px

    @property
    def window_radius_mm(self) -> float:
        """Element-plane radius of every element's window [mm]: the largest spot's
        reach (spot_reach_mm) + the diagonal of the largest per-axis shear shift."""
        return (self.spot_reach_mm(self.spot_radius_max_mm)
                + np.sqrt(2.0) * self.shear_u_max_mm)

    def spot_reach_mm(self, radius_mm):
        """Distance from a spot's centre beyond which it is under 0.14 % of its
        brightness (0.3 grey level; it renders as background): its radius +
        SPOT_REACH_EDGES (3) edge widths s [mm]. Pixels that faint never pass
        the pixel threshold, so the cut changes no G and no centroid."""
        return radius_mm + SPOT_REACH_EDGES * self.spot_edge_mm

    def scaled(self, scale: float) -> "OpticsParams":
        """The optics of the same sensor built `scale` times larger: the field of view,
        spot, feeler-tip and shear-travel lengths times `scale`, the detection threshold
        (grey level * mm^2) times scale^2; pixels, grey levels and forces unchanged, so
        a load renders the same image in pixels."""
        if scale == 1.0:
            return self
        lengths = ("fov_mm", "spot_radius_max_mm", "spot_edge_mm", "spot_tip_radius_mm",
                   "shear_u_max_mm")
        return dataclasses.replace(
            self, detection_threshold=self.detection_threshold * scale ** 2,
            **{name: getattr(self, name) * scale for name in lengths})

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, values: dict) -> "OpticsParams":
        return cls(**values)


@dataclasses.dataclass(frozen=True, eq=False)
class CameraGeometry:
    """Precomputed pixel windows (N elements, K = largest window's pixel count).

    Each window's pixels are sorted by element-plane distance from the rest
    position (so a small spot only needs a window's first pixels) and padded to
    K pixels with the flat index H*W, one past the image: render and
    read through a flat buffer of H*W + 1 values whose last entry is scratch
    (kept at background), so padding never touches the image.

    Attributes:
        flat_index: (N, K) flat pixel index (row * W + col) of each window pixel.
        e_mm: (2, N, K) window pixel centres in the element plane relative to the
            element's rest position: e_mm[0] along x_E, e_mm[1] along y_E [mm];
            the linear un-projection of the image offset through J^-1, with J the
            top-left 2x2 of R_S_E (det J = cos theta). Padding holds 0.
        pixels_within: (R + 1,) pixels_within[j] = the most pixels any window has
            within radius j * radius_step_mm of its rest position.
        radius_step_mm: radius grid step of pixels_within [mm].
        element_pixel_area_mm2: (N,) pixel area mapped onto the dome surface
            (pixel_mm^2 / cos theta) [mm^2].
    """

    flat_index: np.ndarray
    e_mm: np.ndarray
    pixels_within: np.ndarray
    radius_step_mm: float
    element_pixel_area_mm2: np.ndarray


@functools.lru_cache(maxsize=16)
def camera_geometry(layout: DomeLayout, optics: OpticsParams) -> CameraGeometry:
    """Windows of ``layout`` in the image of ``optics`` (cached; both are immutable).

    Raises ValueError when a window leaves the image or two windows share a pixel.
    """
    px, size = optics.pixel_mm, optics.image_size_px
    rest_mm = 1e3 * layout.p_SE[:, :2]
    J = layout.R_S_E[:, :2, :2]
    radius_mm = optics.window_radius_mm
    # J = R_z(phi) diag(cos theta, 1): the azimuthal axis is not foreshortened.
    half = int(np.ceil(radius_mm / px))
    centre_px = np.floor((rest_mm + 0.5 * optics.fov_mm) / px).astype(int)
    steps = np.arange(-half, half + 1)
    col, row = np.broadcast_arrays(centre_px[:, 0, None, None] + steps[None, None, :],
                                   centre_px[:, 1, None, None] + steps[None, :, None])
    if col.min() < 0 or row.min() < 0 or max(col.max(), row.max()) >= size:
        raise ValueError(
            f"element windows (up to {radius_mm:.3f} mm) leave the "
            f"{size}x{size} px image of fov_mm = {optics.fov_mm} mm; enlarge fov_mm "
            "or shrink the spot parameters")
    n = layout.n_elements
    offset_mm = np.stack([(col + 0.5) * px - 0.5 * optics.fov_mm,
                          (row + 0.5) * px - 0.5 * optics.fov_mm], axis=-1).reshape(n, -1, 2)
    e_box = np.einsum("nij,nkj->nki", np.linalg.inv(J), offset_mm - rest_mm[:, None, :])
    e_radius = np.linalg.norm(e_box, axis=-1)
    in_window = e_radius <= radius_mm
    index_box = (row * size + col).reshape(n, -1)
    claims = np.bincount(index_box[in_window], minlength=size * size)
    if claims.max() > 1:
        shared = int(np.flatnonzero(claims > 1)[0])
        owners = np.unique(np.nonzero((index_box == shared) & in_window)[0])
        raise ValueError(
            f"element windows overlap in the image (elements {owners.tolist()} share "
            f"pixel (row, col) = {divmod(shared, size)}); the window radius "
            f"{radius_mm:.3f} mm is too large for this layout at "
            f"{px:.4f} mm/px: use a larger image, smaller spots or fewer elements")
    # Sort each window's pixels by radius (outside pixels last), pad to the longest.
    order = np.argsort(np.where(in_window, e_radius, np.inf), axis=1, kind="stable")
    k = int(in_window.sum(axis=1).max())
    keep = np.take_along_axis(in_window, order, axis=1)[:, :k]
    flat_index = np.where(keep, np.take_along_axis(index_box, order, axis=1)[:, :k],
                          size * size)
    e_mm = np.where(keep[..., None],
                    np.take_along_axis(e_box, order[..., None], axis=1)[:, :k], 0.0)
    step = radius_mm / RADIUS_STEPS
    grid = step * np.arange(RADIUS_STEPS + 1)
    pixels_within = np.max([np.searchsorted(np.sort(radii[inside]), grid, side="right")
                            for radii, inside in zip(e_radius, in_window)], axis=0)
    geometry = CameraGeometry(
        flat_index=flat_index, pixels_within=pixels_within, radius_step_mm=step,
        e_mm=np.ascontiguousarray(np.moveaxis(e_mm, -1, 0), dtype=np.float32),
        element_pixel_area_mm2=px * px / np.cos(layout.theta))
    for value in (geometry.flat_index, geometry.e_mm, geometry.pixels_within,
                  geometry.element_pixel_area_mm2):
        value.setflags(write=False)
    return geometry
