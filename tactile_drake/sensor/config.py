"""The sensor's part of the typed scenario: layout, optics overrides, calibration file,
rates. Plain mutable fields so `yaml_load_typed` can fill them; `make_*` build the
immutable DomeLayout / OpticsParams / Calibration the pipeline uses."""

import dataclasses as dc

from tactile_drake.arm import geometry as geo
from tactile_drake.ranges import ListOf, MappingOf, Range, Text, check_paths
from tactile_drake.sensor.calibration import DEFAULT_PATH, Calibration
from tactile_drake.sensor.camera import OpticsParams
from tactile_drake.sensor.dome import DomeLayout


# The valid range of each field, by name: what a layout, optics or rate inside them
# builds is checked by building it (validate).
SENSOR_RANGES = {
    # 100 ms in the papers; the controllers act on each sample.
    "period": Range(0.005, 1.0, "s"),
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
    ring_*: the element layout (default 1 + 8 + 16 + 16 = 41 elements).
    optics: overrides of OpticsParams fields (camera, spot and feeler laws, noise);
        a calibration made for other optics is refused at construction.
    calibration_file: '' for the packaged calibration (tactile-drake calibrate).
    contact_samples_per_edge: each contact-surface triangle is sampled on an n×n
        barycentric grid (n² samples) to resolve pressure over the elements.
    """
    period: float = 0.1
    ring_polar_deg: list[float] = dc.field(default_factory=lambda: [0.0, 20.0, 40.0, 60.0])
    ring_counts: list[int] = dc.field(default_factory=lambda: [1, 8, 16, 16])
    ring_phase_deg: list[float] = dc.field(default_factory=list)
    footprint_diameter_m: float = 0.002
    optics: dict[str, float] = dc.field(default_factory=dict)
    calibration_file: str = ""
    contact_samples_per_edge: int = 2

    def make_layout(self):
        return DomeLayout(radius_m=geo.DOME_RADIUS,
                          ring_polar_deg=tuple(self.ring_polar_deg),
                          ring_counts=tuple(self.ring_counts),
                          ring_phase_deg=tuple(self.ring_phase_deg) or None,
                          footprint_diameter_m=self.footprint_diameter_m)

    def make_optics(self):
        valid = {f.name for f in dc.fields(OpticsParams)}
        unknown = sorted(set(self.optics) - valid)
        if unknown:
            raise ValueError(f"unknown optics parameter(s) {unknown}; valid: "
                             f"{', '.join(sorted(valid))}")
        integer = {f.name for f in dc.fields(OpticsParams) if f.type in (int, "int")}
        return OpticsParams(**{k: int(v) if k in integer else v
                               for k, v in self.optics.items()})

    def load_calibration(self, layout, optics):
        return Calibration.load(self.calibration_file or DEFAULT_PATH, layout, optics)

    def validate(self, check_calibration=True):
        """Build everything once, so bad layouts, optics or calibration files fail here
        (`check_calibration=False` for making a new calibration)."""
        check_paths(self, SENSOR_RANGES, "sensor.")
        layout, optics = self.make_layout(), self.make_optics()
        if check_calibration:
            self.load_calibration(layout, optics)
