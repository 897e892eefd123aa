"""Scenario parts of the grasp-and-hold experiments of seed 001 §III (stiffness comparison,
sudden weight change, centre / edge push). Each `validate()` checks what the config
alone can tell; what depends on the rest of the scenario (the run's duration, the
object's shape) is checked by the experiment's `check_scenario` before it builds.

Kept free of the station and the experiment builders so the scenario
(`tactile_drake.experiments.scenario`) can hold them.
"""

import dataclasses as dc
import math

from tactile_drake.station.objects import OBJECTS

PUSH_LOCATIONS = ("center", "edge")


def _finite(value):
    return isinstance(value, (int, float)) and math.isfinite(value)


@dc.dataclass
class StiffnessExperimentConfig:
    """Seed 001 Fig. 4: the objects grasped one after the other, each in its own
    simulation of `duration_s`; `scene.object` is not used by this experiment."""
    objects: list[str] = dc.field(default_factory=lambda: ["aluminium_block", "paper_box"])

    def validate(self):
        """Raise ValueError naming the first bad field."""
        if not self.objects:
            raise ValueError("objects must name at least one object")
        graspable = sorted(name for name, spec in OBJECTS.items() if not spec.welded)
        for name in self.objects:
            if name not in graspable:
                raise ValueError(f"objects: '{name}' is not one of {', '.join(graspable)}")
        if len(set(self.objects)) != len(self.objects):
            raise ValueError(f"objects must not repeat, got {self.objects}")


@dc.dataclass
class WeightChangeConfig:
    """Seed 001 Fig. 6: water poured into the held object. `pours` are
    [time_s, volume_ml] pairs in increasing time; each adds volume_ml x 1 g/ml to the
    object's mass, linearly over `pour_duration_s` from time_s. Seed 001 calls it a
    sudden weight change: the default 0 is a step. The sensor sees a pour as the change
    of its elements' centroids in one sample, > dr_G = 0.004 mm only for a quick pour
    (measured on the weight change's creep-free plant: 20 ml as a step 0.0050 mm; 60 ml
    over 1 s 0.0028 mm per sample until the shear margin re-pushes)."""
    pours: list[list[float]] = dc.field(
        default_factory=lambda: [[40.0, 60.0], [55.0, 30.0], [70.0, 20.0]])
    pour_duration_s: float = 0.0

    def validate(self):
        """Raise ValueError naming the first bad pour."""
        if not self.pours:
            raise ValueError("pours must list at least one [time_s, volume_ml] pair")
        previous = -math.inf
        for i, pour in enumerate(self.pours):
            if len(pour) != 2 or not all(_finite(v) for v in pour):
                raise ValueError(f"pours[{i}] must be [time_s, volume_ml], got {pour}")
            time_s, volume_ml = pour
            if time_s < 0:
                raise ValueError(f"pours[{i}]: time must be >= 0 s, got {time_s}")
            if not volume_ml > 0:
                raise ValueError(f"pours[{i}]: volume must be > 0 ml, got {volume_ml}")
            if not time_s > previous:
                raise ValueError(f"pours[{i}]: times must increase, got {time_s} s after "
                                 f"{previous} s")
            previous = time_s
        if not (_finite(self.pour_duration_s) and self.pour_duration_s >= 0):
            raise ValueError(f"pour_duration_s must be >= 0 s, got {self.pour_duration_s}")


@dc.dataclass
class PushConfig:
    """Seed 001 Figs. 7-8: an external force on the held object, through its centre of
    mass (`where: center`) or at the point `edge_point_O_mm` (`where: edge`).

    edge_point_O_mm: the edge application point Q in the object's body frame O (mm);
        it must lie on or in the object. The default is the middle of the wood block's
        top face: with the block at yaw 0, O's z axis is up (-x_AG), so a force along
        z_AG there turns the block about the grip axis y_AG.
    direction_AG: the force's direction in the arm frame AG (normalised; x_AG is down).
    magnitude_N, edge_magnitude_N: the force once ramped up (N), through the centre and
        at the edge. The edge force is smaller: the grip resists turning about its axis
        far less than sliding (at 20 mm from the centre 0.15 N turns the wood block by
        36 degrees over the push, 0.1 N by 13), and seed 001 has it turn only slightly.
    start_s, ramp_s, hold_s: the force is 0 before start_s, rises linearly over ramp_s
        (0 = a step), stays at magnitude_N for hold_s, then is 0 again (s).
    """
    where: str = "center"
    edge_point_O_mm: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 20.0])
    direction_AG: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 1.0])
    magnitude_N: float = 0.4
    edge_magnitude_N: float = 0.1
    start_s: float = 10.0
    ramp_s: float = 1.0
    hold_s: float = 3.0

    def validate(self):
        """Raise ValueError naming the first bad field."""
        if self.where not in PUSH_LOCATIONS:
            raise ValueError(f"where must be one of {PUSH_LOCATIONS}, got '{self.where}'")
        for name in ("edge_point_O_mm", "direction_AG"):
            value = getattr(self, name)
            if len(value) != 3 or not all(_finite(v) for v in value):
                raise ValueError(f"{name} must be 3 finite numbers, got {value}")
        if not math.hypot(*self.direction_AG) > 0:
            raise ValueError(f"direction_AG must not be zero, got {self.direction_AG}")
        for name in ("magnitude_N", "edge_magnitude_N"):
            if not (_finite(getattr(self, name)) and getattr(self, name) > 0):
                raise ValueError(f"{name} must be > 0 N, got {getattr(self, name)}")
        for name in ("start_s", "ramp_s"):
            if not (_finite(getattr(self, name)) and getattr(self, name) >= 0):
                raise ValueError(f"{name} must be >= 0 s, got {getattr(self, name)}")
        if not (_finite(self.hold_s) and self.hold_s > 0):
            raise ValueError(f"hold_s must be > 0 s, got {self.hold_s}")

    @property
    def end_s(self):
        """When the force drops back to 0 (s)."""
        return self.start_s + self.ramp_s + self.hold_s

    @property
    def applied_magnitude_N(self):
        """The magnitude for this run's location (N)."""
        return self.magnitude_N if self.where == "center" else self.edge_magnitude_N

    @property
    def point_O_mm(self):
        """The application point Q in O (mm): the origin of O, the object's centre of
        mass in this project's models, or the edge point."""
        return [0.0, 0.0, 0.0] if self.where == "center" else list(self.edge_point_O_mm)
