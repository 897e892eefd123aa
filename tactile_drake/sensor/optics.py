"""Render the CCD image of the sensing elements' bright spots.

Physics (per element, in the element plane; camera.py describes the image):

* Tip contact (first touch). The conical feelers touch the acrylic with their
  tips. A moulded rubber tip is not a mathematical point: its end is a small
  flat/rounded cap of radius rho_tip (spot_tip_radius_mm), which lies flat on the
  acrylic as soon as the element carries any load. Light is scattered out of the
  dome only where the rubber is in *optical* contact (gap << wavelength,
  frustrated total internal reflection); at first touch the rubber's surface
  roughness keeps most of the cap out of optical contact, and the fraction in
  optical contact grows with the mean contact pressure and saturates once the
  asperities are flattened (rough-contact saturation):
      b(F_z) = b_max (1 - exp(-F_z / F_b)),   F_b = contact_force_N (1 mN),
  so the spot brightens continuously from 0 (no jump in G at touch-down) but
  always over at least the cap's area: even a 1 mN load lights a compact spot
  of ~0.5 mm diameter, not a dim wide blur. This is what makes the centroid of
  a lightly loaded element as precise as that of a heavily loaded one.
* Collapse law (normal load -> lit area). Further load collapses the cones'
  flanks; for a cone pressed on a flat (Sneddon) the contact area first grows
  linearly with force, then ever more slowly as the flattened flanks pile up
  and stiffen the feeler, towards the feelers' full base area:
      A(F_z) = A_tip + (A_max - A_tip) F_z / (F_z + F_c),  rho = sqrt(A / pi)
  (F_c = collapse_force_N, 0.5 N: the hyperbolic saturation keeps dG/dF_z
  within a factor 25 over 0-2 N, so that one image resolves the normal force
  to 3 % or 2 mN from the detection limit to 2 N).
* Spot profile: full brightness inside rho - h, dark beyond rho + h, and a C2
  smootherstep S(s) = s^3 (10 - 15 s + 6 s^2) across the rim band of width 2h
  (h = spot_edge_mm: the rim's flanks come into contact progressively, and the
  fibre scope blurs):
      I(d) = b(F_z) S((rho + h - d) / 2h),   S clipped to [0, 1],
  d the element-plane distance from the spot centre. Compact support: a spot
  has no faint tail, so the centroid (eqs. 6-7) is not weighted by noisy,
  barely-lit pixels far from the centre (with an exponential tail those pixels
  dominate centroid noise); the band is wide enough (2h ~ 1.5 px along the
  meridian of the outer ring) that the sub-pixel centroid follows a shift
  without pixel-locking.
* Shear law (shear load -> spot shift), per element axis so that the sensor's
  own model F_x = f(u_x), F_y = f(u_y) (eq. 2) holds exactly:
      u = u_max tanh(F_t / F_s)   [mm],
  a stiffening feeler: each further micrometre costs more force.
* Camera: background level, Gaussian read noise (each pixel draws one of 65536
  equiprobable normal quantiles, see noise_tables), rounding to 8 bits, clipping.
  One image per sample: nothing is averaged over time.
"""

from __future__ import annotations

import functools

import numpy as np
from scipy import special

from tactile_drake.sensor.kernels import windows as window_kernels
from tactile_drake.sensor.camera import SPOT_REACH_EDGES, OpticsParams, camera_geometry
from tactile_drake.sensor.dome import DomeLayout


def spot_radius_mm(normal_N, optics: OpticsParams):
    """Tip + collapse law: lit radius rho [mm] for normal load(s) [N]; rho_tip
    at the lightest touch, rho_max when fully collapsed; 0 for F_z <= 0."""
    load = np.asarray(normal_N, dtype=float)
    tip2 = optics.spot_tip_radius_mm ** 2
    load_pos = np.maximum(load, 0.0)
    area = tip2 + (optics.spot_radius_max_mm ** 2 - tip2) * load_pos / (
        load_pos + optics.collapse_force_N)
    return np.where(load > 0.0, np.sqrt(area), 0.0)


def contact_brightness(normal_N, optics: OpticsParams):
    """Optical-contact law: b(F_z) [grey levels above background] inside the lit
    area, for normal load(s) [N]; 0 for F_z <= 0, -> spot_brightness."""
    load = np.maximum(np.asarray(normal_N, dtype=float), 0.0)
    return optics.spot_brightness * -np.expm1(-load / optics.contact_force_N)


def shear_displacement_mm(shear_N, optics: OpticsParams):
    """Stiffening shear law u = h(F_t): feeler-tip displacement [mm] per axis."""
    return optics.shear_u_max_mm * np.tanh(np.asarray(shear_N, dtype=float)
                                           / optics.shear_force_scale_N)


# The Gaussian edge Phi(t) tabulated for t = (rho - d) / s in [-SPOT_REACH_EDGES,
# EDGE_T_MAX] (nearest entry; <= 0.04 grey level from the exact value at
# b = 230); beyond the spot's reach (t < -SPOT_REACH_EDGES, < 0.3 grey level,
# which never passes the pixel threshold) the table reads exactly 0, like the
# pixels the renderer skips.
EDGE_T_MAX = 4.0
EDGE_STEPS = 8192
_EDGE_STEP = (EDGE_T_MAX + SPOT_REACH_EDGES) / (EDGE_STEPS - 1)
_EDGE_TABLE = special.ndtr(-SPOT_REACH_EDGES + _EDGE_STEP * np.arange(EDGE_STEPS)
                           ).astype(np.float32)
_EDGE_TABLE[0] = 0.0
_EDGE_TABLE[-1] = 1.0


@functools.lru_cache(maxsize=8)
def edge_lookup(optics: OpticsParams):
    """(table, c, c0): the edge table and its entry (rho - d) c + c0 (float32) for
    t = (rho - d) / s."""
    return (_EDGE_TABLE, np.float32(1.0 / (optics.spot_edge_mm * _EDGE_STEP)),
            np.float32(SPOT_REACH_EDGES / _EDGE_STEP + 0.5))  # + 0.5: nearest entry


def lit_pixels_clip(optics: OpticsParams) -> bool:
    """Whether a lit pixel (spot + background + noise + 1/2) can leave [0, 255]."""
    if optics.read_noise_sigma > 0.0:
        return noise_tables(optics)[2]
    return optics.background_level + 0.5 + optics.spot_brightness >= 256.0


def spot_intensity(d_mm, radius_mm, optics: OpticsParams, brightness=None):
    """Spot grey levels above background at element-plane distance d [mm] from
    the spot centre, for lit radius rho [mm] and brightness b (default the
    full spot_brightness) (broadcasts; float32 in, out). The renderer evaluates it
    per pixel in kernels.windows.render_windows; this numpy form is the reference that
    tests/test_sensor_kernels.py checks the kernel against.

    b [Phi((rho - d) / s) - Phi((-rho - d) / s)], Phi the standard normal CDF,
    s = spot_edge_mm: a lit disc whose rim is blurred by a Gaussian (the radial
    section of a disc convolved with a Gaussian, exact for rho >> s). The second
    term, which makes the spot vanish as rho -> 0, is below 0.3 grey level when
    rho >= SPOT_REACH_EDGES s and is then skipped.
    """
    _, c, c0 = edge_lookup(optics)
    rho = np.asarray(radius_mm, dtype=np.float32)
    d = np.asarray(d_mm, dtype=np.float32)
    b = optics.spot_brightness if brightness is None else np.asarray(brightness, np.float32)

    def edge(centre_index):
        index = d * -c
        index += centre_index
        # take's mode="clip" clamps to the table (below 0: truncation toward 0).
        return np.take(_EDGE_TABLE, index.astype(np.int32), mode="clip")

    out = edge(rho * c + c0)
    if rho.size and rho.min() < SPOT_REACH_EDGES * optics.spot_edge_mm:
        out -= edge(c0 - rho * c)
    out *= b
    return out


NOISE_LEVELS = 65536


@functools.lru_cache(maxsize=8)
def noise_tables(optics: OpticsParams):
    """Read-noise look-up tables indexed by a uniform 16-bit draw j.

    z_j = Phi^-1((j + 1/2) / 65536) is a standard normal quantised to 65536
    equiprobable quantiles (|z| <= 4.3). Returns (offset, background, clip):
    offset[j] = background_level + sigma z_j + 1/2 [grey levels], added to a lit
    pixel's spot intensity so that truncation to an integer rounds it;
    background[j] = the 8-bit value round(background_level + sigma z_j) of an
    unlit pixel, so an unlit pixel costs one table look-up instead of float
    arithmetic; clip: whether a lit pixel can leave [0, 255] at all.
    """
    z = special.ndtri((np.arange(NOISE_LEVELS) + 0.5) / NOISE_LEVELS)
    noise = optics.read_noise_sigma * z
    background = np.clip(np.rint(optics.background_level + noise), 0, 255)
    offset = optics.background_level + 0.5 + noise
    clip = offset.min() < 0.0 or offset.max() + optics.spot_brightness >= 256.0
    return offset.astype(np.float32), background.astype(np.uint8), bool(clip)


def read_noise_draws(rng, n):
    """The uniform 16-bit read-noise draws of an image's first n flat pixels, in flat
    pixel order (the H*W pixels, then the scratch pixel): the generator's raw 64-bit
    words split into four, low bits first (twice as fast as rng.integers). A sample
    draws the same words in kernels.noise.noise_words, only those its loaded windows
    take."""
    return rng.bit_generator.random_raw((n + 3) // 4).view(np.uint16)[:n]


def window_word_runs(optics: OpticsParams, geometry):
    """The read-noise words (four draws each, read_noise_draws) that each window's
    pixels take: (runs (R, 2) int64, [first, end) word of each window row, and
    run_start (N + 1,): element e's runs are runs[run_start[e]:run_start[e + 1]])."""
    size = optics.image_size_px
    runs, run_start = [], [0]
    for index in geometry.flat_index:
        index = index[index < size * size]
        row = index // size
        for r in np.unique(row):
            in_row = index[row == r]
            runs.append((in_row.min() // 4, in_row.max() // 4 + 1))
        run_start.append(len(runs))
    return np.array(runs, dtype=np.int64), np.array(run_start, dtype=np.int64)


def spot_laws(optics: OpticsParams, geometry, load):
    """The three laws for the (L, 3) positive loads `load`, in one pass (this runs per
    sample): float32 (L,) radius [mm] (spot_radius_mm), (L,) peak brightness
    (contact_brightness), (L, 2) shift u [mm] (shear_displacement_mm), and k, how
    many of each window's first pixels the widest spot can reach (pixels are sorted
    by radius: beyond the largest reach every window stays background). The
    arithmetic around tanh and expm1 is kernels.windows.spot_arithmetic's."""
    normal = load[:, 2]
    brightening = np.expm1(normal * (-1.0 / optics.contact_force_N))
    shearing = np.tanh(load[:, :2] * (1.0 / optics.shear_force_scale_N))
    tip2 = optics.spot_tip_radius_mm ** 2
    radius, peak, u_mm, step = window_kernels.spot_arithmetic(
        normal, brightening, shearing, tip2, optics.spot_radius_max_mm ** 2 - tip2,
        optics.collapse_force_N, optics.spot_brightness, optics.shear_u_max_mm,
        np.float32(SPOT_REACH_EDGES * optics.spot_edge_mm),
        np.float32(geometry.radius_step_mm), geometry.pixels_within.size - 1)
    return radius, peak, u_mm, int(geometry.pixels_within[step])


NO_DRAWS = np.zeros(0, np.uint16)  # no read noise


def render_windows(layout: DomeLayout, optics: OpticsParams, loads_E, loaded,
                   draw=NO_DRAWS, draw_start=0):
    """The windows (camera.py) of the loaded elements, in kernels.windows.render_windows.

    Args:
        layout, optics, loads_E: as render_image.
        loaded: (L,) indices of elements with a normal load > 0 (at least one).
        draw: the image's read-noise draws (read_noise_draws) of flat pixels
            draw_start.. onward, at least through the windows' last pixel; NO_DRAWS
            when optics.read_noise_sigma == 0.
    Returns (windows, k):
        windows: (L, K) uint8 grey values in CameraGeometry.flat_index order, the
            first k pixels of each rendered (spot + background + read noise), the
            others and the padding at background_level;
        k: how many pixels of each window the widest spot can reach (spot_laws).
    """
    geometry = camera_geometry(layout, optics)
    radius, peak, u_mm, k = spot_laws(optics, geometry,
                                      np.asarray(loads_E, dtype=float)[loaded])
    table, c, c0 = edge_lookup(optics)
    offset = noise_tables(optics)[0] if draw.size else np.zeros(1, np.float32)
    windows = window_kernels.render_windows(
        loaded, k, geometry.flat_index.shape[1], radius, peak, u_mm, geometry.e_mm,
        geometry.flat_index, optics.image_size_px ** 2, draw, draw_start, offset,
        np.float32(optics.background_level + 0.5), table, c, c0,
        np.float32(SPOT_REACH_EDGES * optics.spot_edge_mm), lit_pixels_clip(optics),
        np.uint8(optics.background_level))
    return windows, k


def render_image(layout: DomeLayout, optics: OpticsParams, loads_E, rng=None):
    """The CCD image for the given true element loads.

    Args:
        layout: the dome layout (N elements).
        optics: camera and material parameters.
        loads_E: (N, 3) true load of each element in its own frame E:
            (shear_x, shear_y, normal) [N], normal > 0 pressing the element.
        rng: numpy.random.Generator for the read noise (unused, may be None,
            when optics.read_noise_sigma == 0).
    Returns:
        (H, W) uint8 image (H = W = optics.image_size_px), row ~ y_S, col ~ x_S.
        Only windows of loaded elements are rendered; with no load and no noise
        the image equals the background level exactly.
    """
    size = optics.image_size_px
    # One scratch pixel past the image absorbs the windows' padding (camera.py).
    draw = NO_DRAWS
    if optics.read_noise_sigma > 0.0:
        draw = read_noise_draws(rng, size * size + 1)
        # An unlit pixel is one table look-up (np.take is faster than fancy indexing).
        image = np.take(noise_tables(optics)[1], draw)
    else:
        image = np.full(size * size + 1, optics.background_level, dtype=np.uint8)
    loaded = np.flatnonzero(np.asarray(loads_E)[:, 2] > 0.0)
    if loaded.size:
        windows, k = render_windows(layout, optics, loads_E, loaded, draw)
        # In-window pixels are unique across elements; padding hits the scratch pixel.
        image[camera_geometry(layout, optics).flat_index[loaded, :k]] = windows[:, :k]
    return image[:-1].reshape(size, size)
