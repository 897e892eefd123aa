"""Example sensor image for the documentation."""

from __future__ import annotations

import pathlib

import numpy as np

from tactile_drake.arm import frames
from tactile_drake.sensor.camera import OpticsParams
from tactile_drake.sensor.dome import DomeLayout
from tactile_drake.sensor.element_loads import element_loads
from tactile_drake.sensor.optics import render_image

DEFAULT_IMAGE_PATH = pathlib.Path("docs") / "sensor_image.png"


def example_loads(layout: DomeLayout) -> np.ndarray:
    """(N, 3) element loads of a 1.2 N press centred 25 deg off the pole with
    0.4 N of shear along x_S, from a Gaussian pressure blob on the dome."""
    radius = layout.radius_m
    theta, phi = np.meshgrid(np.radians(np.linspace(0.0, 75.0, 120)),
                             np.radians(np.arange(0.0, 360.0, 2.0)), indexing="ij")
    u = frames.directions_S(theta, phi).reshape(-1, 3)
    area = (radius ** 2 * np.sin(theta) * np.radians(75.0 / 119) * np.radians(2.0)).ravel()
    centre = np.array([np.sin(np.radians(25.0)), 0.0, np.cos(np.radians(25.0))])
    pressure = np.exp(-0.5 * (np.arccos(np.clip(u @ centre, -1, 1)) / np.radians(14.0)) ** 2)
    pressure *= 1.2 / (pressure * area).sum()
    f_S = -(pressure * area) @ u + np.array([0.4, 0.0, 0.0])
    c = radius * (pressure * area) @ u / (pressure * area).sum()
    m_S_So = np.cross(c, f_S) + np.cross(radius * u - c, -(pressure * area)[:, None] * u).sum(0)
    return element_loads(layout, radius * u, pressure, area, u, f_S, m_S_So)["loads_E"]


def save_example_image(path=DEFAULT_IMAGE_PATH, seed: int = 0) -> pathlib.Path:
    """Render the default sensor under example_loads() and save it as a PNG."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    layout, optics = DomeLayout(), OpticsParams()
    image = render_image(layout, optics, example_loads(layout), np.random.default_rng(seed))
    half = 0.5 * optics.fov_mm
    figure, axes = plt.subplots(figsize=(5.0, 4.3))
    shown = axes.imshow(image, cmap="gray", origin="lower", vmin=0, vmax=255,
                        extent=(-half, half, -half, half))
    axes.set_xlabel("x_S [mm]")
    axes.set_ylabel("y_S [mm]")
    axes.set_title("1.2 N press at 25 deg, 0.4 N shear along x_S", fontsize=10)
    figure.colorbar(shown, label="grey level")
    figure.tight_layout()
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=120)
    plt.close(figure)
    return path
