"""The sensor's part of the typed scenario: layout, optics overrides, calibration file,
rates. Plain mutable fields so `yaml_load_typed` can fill them; `make_*` build the
immutable DomeLayout / OpticsParams / Calibration the pipeline uses."""

import dataclasses as dc

from tactile_drake.arm import geometry as geo
from tactile_drake.sensor.calibration import DEFAULT_PATH, Calibration
from tactile_drake.sensor.camera import OpticsParams
from tactile_drake.sensor.dome import DomeLayout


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
        if not self.period > 0:
            raise ValueError(f"period must be > 0 s, got {self.period}")
        if not self.contact_samples_per_edge >= 1:
            raise ValueError("contact_samples_per_edge must be >= 1, got "
                             f"{self.contact_samples_per_edge}")
        layout, optics = self.make_layout(), self.make_optics()
        if check_calibration:
            self.load_calibration(layout, optics)
