"""Render the CCD image of the sensing elements' bright spots.

Physics (per element, in the element plane; camera.py describes the image):

* Collapse law (normal load -> lit contact area). The conical feelers touch the
  acrylic with their tips; pressing collapses them and the rubber-acrylic contact
  area, which scatters the guided light out of the dome, grows. For a cone pressed
  on a flat (Sneddon) that area grows linearly with force; it saturates at the
  feelers' full base area when they are completely collapsed:
      A(F_z) = A_max (1 - exp(-F_z / F_c)),   contact radius rho = sqrt(A / pi).
* Spot: brightness b inside rho with a soft logistic edge of scale w,
      I(d) = b [L((rho - d) / w) - L((-rho - d) / w)],   L(z) = 1 / (1 + e^-z),
  d the element-plane distance from the spot centre; the second term makes the
  spot vanish smoothly as rho -> 0, so an unloaded element is dark. Its light
  is ~ b pi rho^2 for rho >> w but ~ rho for rho << w (a dim blur), so G rises
  like sqrt(F_z) at the lightest loads; the calibration curve g absorbs this.
* Shear law (shear load -> spot shift), per element axis so that the sensor's
  own model F_x = f(u_x), F_y = f(u_y) (eq. 2) holds exactly:
      u = u_max tanh(F_t / F_s)   [mm],
  a stiffening feeler: each further micrometre costs more force.
* Camera: background level, Gaussian read noise (each pixel draws one of 65536
  equiprobable normal quantiles, see noise_tables), rounding to 8 bits, clipping.
"""

from __future__ import annotations

import functools

import numpy as np
from scipy import special

from tactile_drake.sensor.camera import OpticsParams, camera_geometry
from tactile_drake.sensor.dome import DomeLayout


def spot_radius_mm(normal_N, optics: OpticsParams):
    """Collapse law: spot radius [mm] for normal load(s) [N]; 0 for F_z <= 0."""
    load = np.maximum(np.asarray(normal_N, dtype=float), 0.0)
    return optics.spot_radius_max_mm * np.sqrt(-np.expm1(-load / optics.collapse_force_N))


def shear_displacement_mm(shear_N, optics: OpticsParams):
    """Stiffening shear law u = h(F_t): feeler-tip displacement [mm] per axis."""
    return optics.shear_u_max_mm * np.tanh(np.asarray(shear_N, dtype=float)
                                           / optics.shear_force_scale_N)


def spot_intensity(d_mm, radius_mm, optics: OpticsParams):
    """Spot grey levels above background at element-plane distance d [mm] from
    the spot centre, for contact radius rho [mm] (broadcasts; float32 in, out).

    Evaluates b [L(r - t) - L(-r - t)] (r = rho / w, t = d / w) through the
    identity L(r - t) - L(-r - t) = sinh r / (cosh r + cosh t)
                                  = 2 sinh(r) E / (E (E + 2 cosh r) + 1),  E = e^t,
    one exponential per pixel (this is the renderer's hot loop).
    """
    r = np.asarray(radius_mm, dtype=np.float32) / np.float32(optics.spot_edge_mm)
    E = np.asarray(d_mm, dtype=np.float32) * np.float32(1.0 / optics.spot_edge_mm)
    # Beyond t = 40 the spot is < 1e-17 b; the cap keeps E^2 finite in float32.
    np.minimum(E, np.float32(40.0), out=E)
    np.exp(E, out=E)
    denominator = E + np.float32(2.0) * np.cosh(r)
    denominator *= E
    denominator += np.float32(1.0)
    E *= np.float32(2.0 * optics.spot_brightness) * np.sinh(r)
    E /= denominator
    return E


NOISE_LEVELS = 65536


@functools.lru_cache(maxsize=8)
def noise_tables(optics: OpticsParams):
    """Read-noise look-up tables indexed by a uniform 16-bit draw j.

    z_j = Phi^-1((j + 1/2) / 65536) is a standard normal quantised to 65536
    equiprobable quantiles (|z| <= 4.3). Returns (noise, background): noise[j] =
    sigma z_j [grey levels] for lit pixels, and background[j] = the 8-bit value
    round(background_level + sigma z_j) of an unlit pixel, so an unlit pixel
    costs one table look-up instead of float arithmetic.
    """
    z = special.ndtri((np.arange(NOISE_LEVELS) + 0.5) / NOISE_LEVELS)
    noise = optics.read_noise_sigma * z
    background = np.clip(np.rint(optics.background_level + noise), 0, 255)
    return noise.astype(np.float32), background.astype(np.uint8)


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
    geometry = camera_geometry(layout, optics)
    loads_E = np.asarray(loads_E, dtype=float)
    size = optics.image_size_px
    # One scratch pixel past the image absorbs the windows' padding (camera.py).
    if optics.read_noise_sigma > 0.0:
        noise, background = noise_tables(optics)
        # Raw 64-bit words of the generator split into four uniform 16-bit draws
        # (twice as fast as rng.integers); np.take is faster than fancy indexing.
        words = (size * size + 4) // 4
        draw = rng.bit_generator.random_raw(words).view(np.uint16)[: size * size + 1]
        image = np.take(background, draw)
    else:
        image = np.full(size * size + 1, optics.background_level, dtype=np.uint8)
    loaded = np.flatnonzero(loads_E[:, 2] > 0.0)
    if loaded.size:
        u_mm = shear_displacement_mm(loads_E[loaded, :2], optics).astype(np.float32)
        radius = spot_radius_mm(loads_E[loaded, 2], optics).astype(np.float32)
        # Pixels are sorted by radius: beyond the largest reach every window stays
        # background (the spot is < 0.5 grey level there), so skip them.
        reach = optics.spot_reach_mm(radius) + np.hypot(u_mm[:, 0], u_mm[:, 1])
        step = min(int(np.ceil(reach.max() / geometry.radius_step_mm)),
                   geometry.pixels_within.size - 1)
        k = int(geometry.pixels_within[step])
        index = np.take(geometry.flat_index[:, :k], loaded, axis=0)
        e_x, e_y = np.take(geometry.e_mm[:, :, :k], loaded, axis=1)
        dx, dy = e_x - u_mm[:, 0, None], e_y - u_mm[:, 1, None]
        d_mm = np.sqrt(dx * dx + dy * dy)  # np.hypot is several times slower
        lit = spot_intensity(d_mm, radius[:, None], optics)
        lit += np.float32(optics.background_level)
        if optics.read_noise_sigma > 0.0:
            lit += np.take(noise, np.take(draw, index))
        np.rint(lit, out=lit)
        np.clip(lit, 0, 255, out=lit)
        # In-window pixels are unique across elements; padding hits the scratch pixel.
        image[index] = lit.astype(np.uint8)
    return image[:-1].reshape(size, size)
