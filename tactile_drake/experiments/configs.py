"""Scenario parts of the grasp-and-hold experiments of seed 001 §III (stiffness comparison,
sudden weight change, centre / edge push). Each `validate()` checks what the config
alone can tell; what depends on the rest of the scenario (the run's duration, the
object's shape) is checked by the experiment's `check_scenario` before it builds.

Kept free of the station and the experiment builders so the scenario
(`tactile_drake.experiments.scenario`) can hold them.
"""

import dataclasses as dc
import math

from tactile_drake.ranges import (Choice, ListOf, Range, Row, check_fields, chosen, listed,
                                  positive, ranged, specified)
from tactile_drake.station.objects import OBJECTS

PUSH_LOCATIONS = ("center", "edge")
GRASPABLE = tuple(sorted(name for name, spec in OBJECTS.items() if not spec.welded))


@dc.dataclass
class StiffnessExperimentConfig:
    """Seed 001 Fig. 4: the objects grasped one after the other, each in its own
    simulation of `duration_s`; `scene.object` is not used by this experiment."""
    objects: list[str] = listed(["aluminium_block", "paper_box"], Choice(GRASPABLE), 1,
                                len(GRASPABLE))

    def validate(self):
        """Raise ScenarioError naming the first field outside its range, ValueError if
        an object repeats."""
        check_fields(self, "stiffness_experiment")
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
    pours: list[list[float]] = specified(
        ListOf(Row((Range(0, 3600, "s"), Range(0, 1000, "ml", low_open=True)),
                   "[time_s, volume_ml]"), 1, 20),
        default_factory=lambda: [[40.0, 60.0], [55.0, 30.0], [70.0, 20.0]])
    pour_duration_s: float = ranged(0.0, 0, 60, "s")

    def validate(self):
        """Raise ScenarioError naming the first field outside its range, ValueError if
        the pours' times do not increase."""
        check_fields(self, "weight_change")
        previous = -math.inf
        for i, (time_s, _) in enumerate(self.pours):
            if not time_s > previous:
                raise ValueError(f"pours[{i}]: times must increase, got {time_s} s after "
                                 f"{previous} s")
            previous = time_s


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
    where: str = chosen("center", PUSH_LOCATIONS)
    edge_point_O_mm: list[float] = listed([0.0, 0.0, 20.0], Range(-200, 200, "mm"), 3,
                                          names="[x, y, z]")
    direction_AG: list[float] = listed([0.0, 0.0, 1.0], Range(-1e3, 1e3), 3,
                                       names="[x, y, z]")
    magnitude_N: float = positive(0.4, 10.0, "N")
    edge_magnitude_N: float = positive(0.1, 10.0, "N")
    start_s: float = ranged(10.0, 0, 3600, "s")
    ramp_s: float = ranged(1.0, 0, 600, "s")
    hold_s: float = positive(3.0, 3600, "s")

    def validate(self):
        """Raise ScenarioError naming the first field outside its range, ValueError if
        the direction is zero."""
        check_fields(self, "push")
        if not math.hypot(*self.direction_AG) > 0:
            raise ValueError(f"direction_AG must not be zero, got {self.direction_AG}")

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
