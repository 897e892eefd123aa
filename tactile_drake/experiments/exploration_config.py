"""The exploration run's configuration (seed 002, DESIGN §6): the sinusoidal object and
where and how far the arm slides the fingers along it."""

import dataclasses as dc

from tactile_drake.control.exploration import ExplorationConfig, surface_gap
from tactile_drake.control.exploration_arm import SLIDE_DIRECTION_AG, exploration_arm_path
from tactile_drake.arm.kinematics import arm_ik, finger_ik
from tactile_drake.experiments.sinusoid_profile import SinusoidProfile
from tactile_drake.ranges import Range, check_fields, listed, positive, ranged


@dc.dataclass
class SinusoidObjectConfig:
    """The sinusoidal wooden object of seed 002 (Fig. 5): its SinusoidProfile (length,
    min_width, max_width in m; periods) and its thickness (m, along x_AG). Hard: rigid
    hydroelastic, welded to the arm's torso.

    Seed 002 gives 285 mm long, 30 mm wide, three convex and two concave parts, but not
    the narrowest width; its "minimum width at 10 mm" is the fingers' stop
    (controller.min_width), not the object's. Fig. 7 read as dome-centre x with width =
    x1 - x2 - 2R (R = 10 mm): the convex peak (166 s) is 26.45 + 24.54 - 20 = 31.0 mm,
    the stated 30 mm; the concave peak (58 s) is 12.72 + 10.99 - 20 = 3.7 mm, the
    default min_width, with both dome centres just outside the stop at 10 mm from the
    centre line. Per side that is a 6.6 mm amplitude, a steepest slope of 16 deg over
    the 142.5 mm period (14 mm, read against a 10 mm surface-gap stop, gave 10 deg and
    kept the contact on the pole element). A profile down to a wider stop (e.g.
    min_width = controller.min_width = 10 mm) stays possible; its metrics say where
    the stop engaged (analysis.exploration_metrics.stop_engagements)."""
    length: float = positive(SinusoidProfile.length, 1, "m")
    min_width: float = positive(SinusoidProfile.min_width, 0.2, "m")
    max_width: float = positive(SinusoidProfile.max_width, 0.2, "m")
    periods: float = positive(SinusoidProfile.periods, 20)
    thickness: float = positive(0.030, 0.2, "m")

    def profile(self):
        return SinusoidProfile(length=self.length, min_width=self.min_width,
                               max_width=self.max_width, periods=self.periods)


@dc.dataclass
class ExplorationExperimentConfig:
    """The exploration run (DESIGN §6). Lengths m, speeds m/s.

    object: the SinusoidObjectConfig.
    p_AG_FG_start: the FG origin at the start (AG); the object's centre line passes
        through it, level with the dome centres, at start_position along the object.
    start_position: position s along the object where the fingers start.
    explored_length: how far the arm slides FG along SLIDE_DIRECTION_AG once both
        fingers have touched.
    arm_speed: the sliding speed (0.5 mm/s in seed 002).
    controller: the fingers' ExplorationConfig.
    """
    object: SinusoidObjectConfig = dc.field(default_factory=SinusoidObjectConfig)
    p_AG_FG_start: list[float] = listed([0.200, 0.250, 0.150], Range(-1.0, 1.0, "m"), 3,
                                        names="[x, y, z]")
    start_position: float = ranged(0.015, 0, 1, "m")
    explored_length: float = positive(0.255, 1, "m")
    arm_speed: float = positive(0.0005, 0.05, "m/s")
    controller: ExplorationConfig = dc.field(default_factory=lambda: ExplorationConfig(
        initial_fingertip_x_FG=[0.028, -0.028]))

    def p_AG_FG_end(self):
        """The FG origin once the arm has slid explored_length (m, AG)."""
        return exploration_arm_path(self.p_AG_FG_start, SLIDE_DIRECTION_AG, 1.0,
                                    self.explored_length)

    def validate(self):
        """Raise ScenarioError naming the first field outside its range, ValueError for
        the first rule joining fields that fails, before anything is built."""
        check_fields(self, "exploration")
        check_fields(self.object, "exploration.object")
        self.controller.validate()
        profile = self.object.profile()
        c = self.controller
        if not self.object.thickness > 2 * c.dome_radius:
            raise ValueError("object.thickness must exceed the dome diameter "
                             f"{2 * c.dome_radius} m, got {self.object.thickness}")
        if not profile.min_width >= c.min_width:
            raise ValueError(
                f"object.min_width = {profile.min_width * 1e3:g} mm is below the "
                f"fingers' minimum width controller.min_width = {c.min_width * 1e3:g} "
                "mm: the fingers would stop before touching the narrow parts")
        if not surface_gap(*c.initial_fingertip_x_FG, c.dome_radius) > profile.max_width:
            raise ValueError("controller.initial_fingertip_x_FG must open the dome "
                             "surfaces wider than object.max_width = "
                             f"{profile.max_width * 1e3:g} mm, got "
                             f"{c.initial_fingertip_x_FG}")
        end = self.start_position + self.explored_length
        if not c.dome_radius <= self.start_position < end <= profile.length - c.dome_radius:
            raise ValueError(
                f"start_position = {self.start_position} m and explored_length = "
                f"{self.explored_length} m must keep the domes on the object: within "
                f"[{c.dome_radius}, {profile.length - c.dome_radius}] m along it")
        arm_ik(self.p_AG_FG_start, what="p_AG_FG_start")
        arm_ik(self.p_AG_FG_end(), what="the end of the slide (p_AG_FG_start + "
                                        "explored_length along -z_AG)")
        for x in (c.initial_fingertip_x_FG[0], -c.initial_fingertip_x_FG[1],
                  c.dome_radius + 0.5 * c.min_width):
            finger_ik(x, what="controller fingertip x_FG")
