"""The compiled kernels against the numpy code they replace: bit-identical."""

import dataclasses

import numpy as np
import pytest

from tactile_drake.sensor.camera import SPOT_REACH_EDGES, OpticsParams, camera_geometry
from tactile_drake.sensor.dome import DomeLayout, dense_layout
from tactile_drake.sensor.kernels import render_windows
from tactile_drake.sensor.optics import (edge_lookup, lit_pixels_clip, noise_tables,
                                         read_noise_draws, render_spots, spot_laws)
from tactile_drake.sensor.bench import scaled_optics

OPTICS = OpticsParams()
CASES = [(DomeLayout(), OPTICS),
         (DomeLayout(), dataclasses.replace(OPTICS, read_noise_sigma=0.0)),
         # Noise wide enough that lit pixels clip at 0 and 255.
         (DomeLayout(), dataclasses.replace(OPTICS, read_noise_sigma=12.0,
                                            background_level=20)),
         (dense_layout(164), scaled_optics(dense_layout(164)))]


def random_loads(rng, n):
    loads = np.zeros((n, 3))
    loaded = rng.random(n) < 0.4
    loads[loaded, 2] = 10.0 ** rng.uniform(-3.5, 0.5, loaded.sum())
    loads[loaded, :2] = rng.uniform(-1.5, 1.5, (loaded.sum(), 2))
    return loads


@pytest.mark.parametrize("case", range(len(CASES)))
def test_render_windows_is_render_spots(case):
    layout, optics = CASES[case]
    geometry = camera_geometry(layout, optics)
    size = optics.image_size_px
    rng = np.random.default_rng(case)
    for _ in range(20):
        loads = random_loads(rng, layout.n_elements)
        loaded = np.flatnonzero(loads[:, 2] > 0.0)
        draw, start, offset = np.zeros(0, np.uint16), 0, np.zeros(1, np.float32)
        if optics.read_noise_sigma > 0.0:
            start = int(rng.integers(0, geometry.flat_span[loaded, 0].min() + 1))
            draw = read_noise_draws(rng, size * size + 1, start)
            offset = noise_tables(optics)[0]
        _, index, grey = render_spots(layout, optics, loads, draw if draw.size else None,
                                      start)
        expected = np.full((loaded.size, geometry.flat_index.shape[1]),
                           optics.background_level, dtype=np.uint8)
        expected[:, :index.shape[1]] = np.where(index < size * size, grey,
                                                np.uint8(optics.background_level))
        radius, peak, u_mm, k = spot_laws(optics, geometry, loads[loaded])
        table, c, c0 = edge_lookup(optics)
        windows = render_windows(
            loaded, k, geometry.flat_index.shape[1], radius, peak, u_mm, geometry.e_mm,
            geometry.flat_index, size * size, draw, start, offset,
            np.float32(optics.background_level + 0.5), table, c, c0,
            bool(radius.min() < SPOT_REACH_EDGES * optics.spot_edge_mm),
            lit_pixels_clip(optics), np.uint8(optics.background_level))
        np.testing.assert_array_equal(windows, expected)
