"""The sensor's part of the typed scenario: dome radius and pole, layout, optics overrides,
calibration file, rates. Plain mutable fields so `yaml_load_typed` can fill them; `make_*`
build the immutable DomeLayout / OpticsParams / Calibration the pipeline uses."""

import dataclasses as dc

import numpy as np

from tactile_drake.ranges import ListOf, MappingOf, Range, Text, check_paths
from tactile_drake.sensor.calibration import DEFAULT_PATH, Calibration, run_calibration
from tactile_drake.sensor.camera import OpticsParams
from tactile_drake.sensor.dome import DomeLayout

# The papers' dome, for which the layout's footprint and the optics are given.
REFERENCE_RADIUS_M = 0.010
# The radii a sensor can be built and calibrated for (m).
DOME_RADIUS_RANGE_M = (0.005, 0.020)


# The valid range of each field, by name: what a layout, optics or rate inside them
# builds is checked by building it (validate).
SENSOR_RANGES = {
    # 100 ms in the papers; the controllers act on each sample.
    "period": Range(0.005, 1.0, "s"),
    "dome_radius_m": Range(*DOME_RADIUS_RANGE_M, "m"),
    "pole_direction_G": ListOf(Range(-1, 1), 3, 3, "(x_G, y_G, z_G)"),
    "ring_polar_deg": ListOf(Range(0, 90, "deg"), 1, 10),
    "ring_counts": ListOf(Range(1, 64, integer=True), 1, 10),
    "ring_phase_deg": ListOf(Range(-360, 360, "deg"), 0, 10),
    "footprint_diameter_m": Range(1e-4, 0.01, "m"),
    "optics": MappingOf({
        "image_size_px": Range(16, 2000, "px", integer=True),
        "fov_mm": Range(0, 100, "mm", low_open=True),
        "background_level": Range(0, 255, integer=True),
        "read_noise_sigma": Range(0, 50),
        "spot_brightness": Range(0, 255, low_open=True),
        "spot_radius_max_mm": Range(0, 5, "mm", low_open=True),
        "collapse_force_N": Range(0, 10, "N", low_open=True),
        "spot_edge_mm": Range(0, 5, "mm", low_open=True),
        "spot_tip_radius_mm": Range(0, 5, "mm", low_open=True),
        "contact_force_N": Range(0, 10, "N", low_open=True),
        "shear_u_max_mm": Range(0, 5, "mm", low_open=True),
        "shear_force_scale_N": Range(0, 10, "N", low_open=True),
        "pixel_threshold": Range(0, 255, low_open=True),
        "detection_threshold": Range(0, 1e4, low_open=True),
    }),
    "calibration_file": Text(),
    "contact_samples_per_edge": Range(1, 10, integer=True),
}


@dc.dataclass
class SensorConfig:
    """Optical three-axis tactile sensor (seed 000 §II, seed 001 §II).

    period: sampling interval (s; 100 ms in the papers).
    dome_radius_m: the dome's radius (m), within DOME_RADIUS_RANGE_M (5-20 mm). A
        sensor of any radius is the papers' 10 mm one scaled by dome_radius_m / 10 mm:
        the layout keeps its angles, footprint_diameter_m and the optics' lengths
        (field of view, spots, feeler tips and travel; given for the 10 mm dome)
        scale with it, the image keeps its pixels and forces are not scaled. Each
        radius has its own calibration (`calibrate`, `tactile-drake calibrate`).
    pole_direction_G: the dome's pole z_S as a direction in the dome geometry's
        frame G (normalised here): a sphere's frame fixes the pole by this
        convention, a hemisphere must bulge toward it. OpticalTactileSensor.AddToBuilder
        puts S there and refuses a sensor frame whose z_S points elsewhere.
    ring_*: the element layout (default 1 + 8 + 16 + 16 = 41 elements).
    footprint_diameter_m: one element's footprint on the 10 mm dome (m; scaled).
    optics: overrides of OpticsParams fields for the 10 mm dome (scaled like the
        defaults); a calibration made for other optics is refused at construction.
    calibration_file: '' for the packaged calibration (the 10 mm dome's).
    contact_samples_per_edge: each contact-surface triangle is sampled on an n×n
        barycentric grid (n² samples) to resolve pressure over the elements.
    """
    period: float = 0.1
    dome_radius_m: float = REFERENCE_RADIUS_M
    pole_direction_G: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 1.0])
    ring_polar_deg: list[float] = dc.field(default_factory=lambda: [0.0, 20.0, 40.0, 60.0])
    ring_counts: list[int] = dc.field(default_factory=lambda: [1, 8, 16, 16])
    ring_phase_deg: list[float] = dc.field(default_factory=list)
    footprint_diameter_m: float = 0.002
    optics: dict[str, float] = dc.field(default_factory=dict)
    calibration_file: str = ""
    contact_samples_per_edge: int = 2

    @property
    def scale(self):
        """dome_radius_m over the 10 mm reference dome."""
        return self.dome_radius_m / REFERENCE_RADIUS_M

    def make_layout(self):
        return DomeLayout(radius_m=self.dome_radius_m,
                          ring_polar_deg=tuple(self.ring_polar_deg),
                          ring_counts=tuple(self.ring_counts),
                          ring_phase_deg=tuple(self.ring_phase_deg) or None,
                          footprint_diameter_m=self.footprint_diameter_m * self.scale)

    def make_optics(self):
        valid = {f.name for f in dc.fields(OpticsParams)}
        unknown = sorted(set(self.optics) - valid)
        if unknown:
            raise ValueError(f"unknown optics parameter(s) {unknown}; valid: "
                             f"{', '.join(sorted(valid))}")
        integer = {f.name for f in dc.fields(OpticsParams) if f.type in (int, "int")}
        return OpticsParams(**{k: int(v) if k in integer else v
                               for k, v in self.optics.items()}).scaled(self.scale)

    def pole_G(self):
        """pole_direction_G as a unit vector (ValueError unless 3 finite, not all 0)."""
        pole = np.asarray(self.pole_direction_G, dtype=float)
        norm = np.linalg.norm(pole) if pole.shape == (3,) else 0.0
        if not (np.isfinite(norm) and norm > 0):
            raise ValueError("pole_direction_G must be 3 numbers, not all zero, got "
                             f"{self.pole_direction_G}")
        return pole / norm

    def load_calibration(self, layout, optics):
        return Calibration.load(self.calibration_file or DEFAULT_PATH, layout, optics)

    def calibrate(self, seed=0):
        """A new Calibration for this layout and optics, at any dome radius in range
        (known loads pressed on every element; save it and name it in
        calibration_file)."""
        self.validate(check_calibration=False)
        return run_calibration(optics=self.make_optics(), seed=seed,
                               layout=self.make_layout())

    def validate(self, check_calibration=True):
        """Build everything once, so bad layouts, optics or calibration files fail here
        (`check_calibration=False` for making a new calibration)."""
        check_paths(self, SENSOR_RANGES, "sensor.")
        self.pole_G()
        layout, optics = self.make_layout(), self.make_optics()
        if check_calibration:
            self.load_calibration(layout, optics)
