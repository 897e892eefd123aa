"""The sinusoidal wooden object of seed 002: its width as a function of position along
its length. Pure functions, shared by the mesh generator and the exploration metrics."""

import dataclasses as dc
import math

import numpy as np


@dc.dataclass(frozen=True)
class SinusoidProfile:
    """Width w(s) = mean + amplitude * cos(2 pi periods s / length), s in [0, length].

    The default (seed 002): 285 mm long, 10-30 mm wide, two periods, i.e. three convex
    (wide) and two concave (narrow) parts. Lengths in metres.
    """
    length: float = 0.285
    min_width: float = 0.010
    max_width: float = 0.030
    periods: float = 2.0
    samples_per_period: int = 64

    def __post_init__(self):
        if not self.length > 0:
            raise ValueError(f"sinusoid profile: length must be > 0, got {self.length}")
        if not 0 < self.min_width <= self.max_width:
            raise ValueError("sinusoid profile: need 0 < min_width <= max_width, got "
                             f"min_width={self.min_width}, max_width={self.max_width}")
        if not self.periods > 0:
            raise ValueError(f"sinusoid profile: periods must be > 0, got {self.periods}")

    @property
    def period(self):
        return self.length / self.periods

    def width(self, s):
        s = np.asarray(s, dtype=float)
        mean = 0.5 * (self.max_width + self.min_width)
        amplitude = 0.5 * (self.max_width - self.min_width)
        return mean + amplitude * np.cos(2 * math.pi * s / self.period)

    def half_width(self, s):
        return 0.5 * self.width(s)

    def sample_positions(self):
        n = max(2, int(math.ceil(self.periods * self.samples_per_period)) + 1)
        return np.linspace(0.0, self.length, n)

    def describe(self):
        return (f"length {self.length * 1e3:g} mm, width {self.min_width * 1e3:g}-"
                f"{self.max_width * 1e3:g} mm, {self.periods:g} periods")
