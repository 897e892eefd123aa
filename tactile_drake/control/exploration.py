"""The exploration controller of seed 002 (Fig. 6, Table 1): the fingers touch the
object, then keep each finger's normal force between F1 and F2 while the arm slides the
hand along the object, so the fingertip positions trace the object's contour.

Per finger k, each 25 ms tick (ExplorationFlag):
    APPROACH  close at approach_speed until touch (the "Touch" block), then
    OPEN      F_k > F2        open (away from the object) at v_p
    HOLD      F1 < F_k <= F2  no motion
    CLOSE     F_k <= F1       close at v_p, stopping once the dome surfaces are
                              min_width apart (the flag stays CLOSE)
Touch is latched per finger: a new sensor sample with any element's |d_i| > dr (the
tangential increment of seed 002), or F_k > F1 on any tick. Each finger regulates on
its own force only; `touched` is set once both fingers have touched (the end of the
Touch block, when the arm may start sliding).

Signals (per finger k, sampled by the sensor every 100 ms, read every 25 ms):
    F_k      total measured normal force, sum of the elements' F_z (N)
    |d_i|    element i's centroid displacement per sample, hypot(dx_i, dy_i) (m)

Motion: each finger's dome-centre target moves along x_FG; finger 1 (at +x_FG) closes
toward -x_FG, finger 2 (at -x_FG) toward +x_FG. The force is 100 ms old when read, so a
moving finger travels v_p x 100 ms = 0.1 mm per sample on stale data; the band
F2 - F1 = 0.12 N is crossed in one sample only if the contact stiffness is below
(F2 - F1) / 0.1 mm = 1.2 N/mm, otherwise the finger chatters between CLOSE and OPEN.

Contour metrics: with the pole facing the object, a finger's dome centre minus the dome
radius is the object's surface; on a slope of angle alpha the dome touches off its pole,
which biases that estimate outward by about R alpha^2 / 2 (0.23 mm for R = 10 mm on the
steepest part of the default SinusoidProfile), and the dome's penetration F_k / k biases
it inward.
"""

import dataclasses as dc
import enum

import numpy as np
from pydrake.systems.framework import LeafSystem

from tactile_drake import arm_geometry as geo
from tactile_drake.control.finger_controller import CLOSING_DIRECTION_FG
from tactile_drake.control.stiffness import total_normal_force
from tactile_drake.kinematics import arm_ik, finger_ik
from tactile_drake.sinusoid_profile import SinusoidProfile


class ExplorationFlag(enum.IntEnum):
    APPROACH = 0
    CLOSE = 1
    HOLD = 2
    OPEN = 3


# Sign of a touched finger's motion toward the object, times v_p, for each flag.
FLAG_CLOSING_SPEED_SIGN = {ExplorationFlag.CLOSE: 1.0, ExplorationFlag.HOLD: 0.0,
                           ExplorationFlag.OPEN: -1.0}


def surface_gap(x1, x2, dome_radius):
    """Distance between the two dome surfaces (m): x1 - x2 - 2 dome_radius, from the
    dome-centre x_FG of fingers 1 and 2 (m)."""
    return x1 - x2 - 2 * dome_radius


@dc.dataclass
class ExplorationConfig:
    """Parameters (seed 002 Table 1). Lengths m, speeds m/s, forces N, times s.

    lower_force (F1), upper_force (F2): compared with each finger's total measured
        normal force F_k; F_k > lower_force also counts as touch.
    touch_displacement (dr): touch if any element of that finger has |d_i| > dr on a
        new sample.
    repush_speed (v_p): CLOSE and OPEN speed. approach_speed: APPROACH speed.
    min_width: the closest the two dome surfaces may come, i.e. dome-centre
        separation minus 2 dome_radius.
    initial_fingertip_x_FG: dome-centre x_FG of fingers 1, 2 at the start.
    """
    period: float = 0.025
    lower_force: float = 0.08
    upper_force: float = 0.2
    touch_displacement: float = 0.004e-3
    repush_speed: float = 0.001
    approach_speed: float = 0.001
    min_width: float = 0.010
    dome_radius: float = geo.DOME_RADIUS
    initial_fingertip_x_FG: list[float] = dc.field(default_factory=lambda: [0.035, -0.035])

    def __post_init__(self):
        self.validate()

    def validate(self):
        """Raise ValueError naming the first bad field (also after YAML loading, which
        sets fields one by one)."""
        positive = ("period", "lower_force", "upper_force", "touch_displacement",
                    "repush_speed", "approach_speed", "dome_radius")
        for name in positive:
            if not getattr(self, name) > 0:
                raise ValueError(f"exploration: {name} must be > 0, got "
                                 f"{getattr(self, name)}")
        if not self.lower_force < self.upper_force:
            raise ValueError("exploration: need lower_force F1 < upper_force F2, got "
                             f"{self.lower_force} >= {self.upper_force}")
        if not self.min_width >= 0:
            raise ValueError(f"exploration: min_width must be >= 0, got {self.min_width}")
        if len(self.initial_fingertip_x_FG) != 2:
            raise ValueError("exploration: initial_fingertip_x_FG must be the x_FG of "
                             f"fingers 1, 2 (m), got {self.initial_fingertip_x_FG}")
        x1, x2 = self.initial_fingertip_x_FG
        if not surface_gap(x1, x2, self.dome_radius) >= self.min_width:
            raise ValueError("exploration: initial_fingertip_x_FG must put finger 1 on "
                             "the +x side of finger 2 with the dome surfaces at least "
                             f"min_width = {self.min_width} m apart, got {(x1, x2)}")


# The arm slides the hand along -z_AG: the fingers close along x_FG = y_AG in the grasp
# posture (kinematics.R_AG_FG_GRASP), so the object's width lies along y_AG and its
# length along z_AG.
SLIDE_DIRECTION_AG = (0.0, 0.0, -1.0)


@dc.dataclass
class SinusoidObjectConfig:
    """The sinusoidal wooden object of seed 002 (Fig. 5): its SinusoidProfile (length,
    min_width, max_width in m; periods) and its thickness (m, along x_AG). Hard: rigid
    hydroelastic, welded to the arm's torso."""
    length: float = SinusoidProfile.length
    min_width: float = SinusoidProfile.min_width
    max_width: float = SinusoidProfile.max_width
    periods: float = SinusoidProfile.periods
    thickness: float = 0.030

    def profile(self):
        return SinusoidProfile(length=self.length, min_width=self.min_width,
                               max_width=self.max_width, periods=self.periods)


@dc.dataclass
class ExplorationExperimentConfig:
    """The exploration run (DESIGN §6). Lengths m, speeds m/s.

    object: the SinusoidObjectConfig.
    p_AG_FG_start: the FG origin at the start (AG); the object's centre line passes
        through it, level with the dome centres, at start_s along the object.
    start_s: position along the object where the fingers start.
    explored_length: how far the arm slides FG along SLIDE_DIRECTION_AG once both
        fingers have touched.
    arm_speed: the sliding speed (0.5 mm/s in seed 002).
    controller: the fingers' ExplorationConfig.
    """
    object: SinusoidObjectConfig = dc.field(default_factory=SinusoidObjectConfig)
    p_AG_FG_start: list[float] = dc.field(default_factory=lambda: [0.200, 0.250, 0.150])
    start_s: float = 0.015
    explored_length: float = 0.255
    arm_speed: float = 0.0005
    controller: ExplorationConfig = dc.field(default_factory=lambda: ExplorationConfig(
        initial_fingertip_x_FG=[0.028, -0.028]))

    def p_AG_FG_end(self):
        """The FG origin once the arm has slid explored_length (m, AG)."""
        return exploration_arm_path(self.p_AG_FG_start, SLIDE_DIRECTION_AG, 1.0,
                                    self.explored_length)

    def validate(self):
        """Raise ValueError naming the first bad field, before anything is built."""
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
        for name in ("explored_length", "arm_speed"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")
        end_s = self.start_s + self.explored_length
        if not c.dome_radius <= self.start_s < end_s <= profile.length - c.dome_radius:
            raise ValueError(
                f"start_s = {self.start_s} m and explored_length = "
                f"{self.explored_length} m must keep the domes on the object: within "
                f"[{c.dome_radius}, {profile.length - c.dome_radius}] m along it")
        if len(self.p_AG_FG_start) != 3:
            raise ValueError(f"p_AG_FG_start must be 3 numbers (m), got "
                             f"{self.p_AG_FG_start}")
        arm_ik(self.p_AG_FG_start, what="p_AG_FG_start")
        arm_ik(self.p_AG_FG_end(), what="the end of the slide (p_AG_FG_start + "
                                        "explored_length along -z_AG)")
        for x in (c.initial_fingertip_x_FG[0], -c.initial_fingertip_x_FG[1],
                  c.dome_radius + 0.5 * c.min_width):
            finger_ik(x, what="controller fingertip x_FG")


@dc.dataclass(frozen=True)
class ExplorationState:
    """flags (2,) ExplorationFlag of fingers 1, 2 at the last tick; fingertip_x_FG (2,)
    target dome-centre x_FG (m); last_sample: the sensor sample value seen last."""
    flags: tuple
    fingertip_x_FG: np.ndarray
    last_sample: float = -np.inf

    @classmethod
    def initial(cls, config):
        return cls((ExplorationFlag.APPROACH,) * 2,
                   np.array(config.initial_fingertip_x_FG, float))

    @property
    def touched(self):
        """True once both fingers have touched."""
        return ExplorationFlag.APPROACH not in self.flags


@dc.dataclass(frozen=True)
class ExplorationInputs:
    """element_forces (2, N, 3) N; displacements (2, N, 2) m, per sample, along x_E, y_E;
    sample: sensor sample index or time (a change means a new sample)."""
    element_forces: np.ndarray
    displacements: np.ndarray
    sample: float


@dc.dataclass(frozen=True)
class ExplorationOutputs:
    """fingertip_x_FG (2,) m; flags (2,) ExplorationFlag; touched: bool."""
    fingertip_x_FG: np.ndarray
    flags: tuple
    touched: bool


def regulation_flag(normal_force, config):
    """CLOSE, HOLD or OPEN for a touched finger's total normal force F_k (N)."""
    if normal_force > config.upper_force:
        return ExplorationFlag.OPEN
    if normal_force > config.lower_force:
        return ExplorationFlag.HOLD
    return ExplorationFlag.CLOSE


def exploration_step(state, inputs, config):
    """One tick: returns (next ExplorationState, ExplorationOutputs)."""
    dt = config.period
    new_sample = inputs.sample != state.last_sample
    forces = [total_normal_force(f) for f in inputs.element_forces]  # F_k (N)
    displacement = np.hypot(  # (2,) each finger's largest element |d_i| (m)
        inputs.displacements[..., 0], inputs.displacements[..., 1]).max(axis=1)
    flags, close = [], np.zeros(2)  # close: distance toward the object this tick (m)
    for k in range(2):
        touched = (state.flags[k] != ExplorationFlag.APPROACH
                   or forces[k] > config.lower_force
                   or (new_sample and displacement[k] > config.touch_displacement))
        if touched:
            flags.append(regulation_flag(forces[k], config))
            close[k] = FLAG_CLOSING_SPEED_SIGN[flags[k]] * config.repush_speed * dt
        else:
            flags.append(ExplorationFlag.APPROACH)
            close[k] = config.approach_speed * dt

    # The closing fingers share what is left above min_width, in proportion.
    closing = np.clip(close, 0.0, None)
    allowance = max(surface_gap(*state.fingertip_x_FG, config.dome_radius)
                    - config.min_width, 0.0)
    if closing.sum() > allowance:
        close = np.where(close > 0.0, closing * allowance / closing.sum(), close)
    x = state.fingertip_x_FG + CLOSING_DIRECTION_FG * close
    new_state = ExplorationState(tuple(flags), x, inputs.sample)
    return new_state, ExplorationOutputs(x, new_state.flags, new_state.touched)


def exploration_arm_path(start_p_AG, direction_AG, speed, t, max_distance=np.inf):
    """Point moving from start_p_AG (3,) along direction_AG (3,, any non-zero length) at
    speed (m/s) for t s, held at the start for t < 0 and after max_distance (m).
    Returns (3,) in the same frame, m."""
    direction = np.asarray(direction_AG, dtype=float)
    norm = np.linalg.norm(direction)
    if not norm > 0:
        raise ValueError("exploration_arm_path: direction_AG must be non-zero")
    if not speed >= 0:
        raise ValueError(f"exploration_arm_path: speed must be >= 0, got {speed}")
    distance = min(speed * max(t, 0.0), max_distance)
    return np.asarray(start_p_AG, dtype=float) + distance * direction / norm


def reconstruct_contour(fingertip_x1, fingertip_x2, dome_radius):
    """Object surface seen by each finger, as distances from the FG origin (m).

    fingertip_x1, fingertip_x2: (n,) dome-centre x_FG of fingers 1, 2 (m).
    Returns (2, n): x1 - R and -x2 - R, each finger's dome centre minus the dome radius
    (the pole assumed to face the object); their sum is the estimated object width.
    """
    return np.stack([np.asarray(fingertip_x1, float) - dome_radius,
                     -np.asarray(fingertip_x2, float) - dome_radius])


def contour_errors(s_positions, estimated_width, profile, mask):
    """Width error against profile.width(s) over the samples where mask is true.

    s_positions: (n,) position along the object (m); estimated_width: (n,) m;
    profile: SinusoidProfile; mask: (n,) bool. Returns dict of rms_mm and max_mm (the
    rms and largest absolute error, mm) and explored_length_mm (span of s, mm).
    """
    mask = np.asarray(mask, dtype=bool)
    if not mask.any():
        raise ValueError("contour_errors: mask selects no samples")
    s = np.asarray(s_positions, dtype=float)[mask]
    error = np.asarray(estimated_width, dtype=float)[mask] - profile.width(s)
    return dict(rms_mm=1e3 * float(np.sqrt(np.mean(error ** 2))),
                max_mm=1e3 * float(np.abs(error).max()),
                explored_length_mm=1e3 * float(s.max() - s.min()))


def share_in_band(normal_forces, lower_force, upper_force):
    """Fraction of normal forces F (N) in the HOLD band lower_force < F <= upper_force."""
    forces = np.asarray(normal_forces, dtype=float)
    if forces.size == 0:
        raise ValueError("share_in_band: no forces given")
    return float(np.mean((forces > lower_force) & (forces <= upper_force)))


class ExplorationController(LeafSystem):
    """Both fingers' exploration controller, updated every config.period s (25 ms).

    Args:
        config: ExplorationConfig.
        num_elements: N, sensing elements per fingertip (41).
    Input ports (k = 1, 2):
        finger{k}_element_forces (3N): measured forces, row-major (N, 3), (F_x, F_y, F_z) N.
        finger{k}_displacements (2N): centroid displacement per sample, row-major (N, 2)
            along the element's x_E, y_E (m).
        sensor_sample (1): the sensor's sample index or sample time.
    Output ports (all from discrete state):
        fingertip_targets (2): target dome-centre x_FG of fingers 1, 2 (m).
        flags (2): ExplorationFlag of fingers 1, 2.
        touched (1): 1 once both fingers have touched, else 0.
    """

    def __init__(self, config=None, num_elements=41):
        super().__init__()
        self._config = config if config is not None else ExplorationConfig()
        self._n = num_elements
        self._force_ports = [self.DeclareVectorInputPort(
            name=f"finger{k}_element_forces", size=3 * num_elements)
            for k in geo.FINGER_NAMES]
        self._displacement_ports = [self.DeclareVectorInputPort(
            name=f"finger{k}_displacements", size=2 * num_elements)
            for k in geo.FINGER_NAMES]
        self._sample_port = self.DeclareVectorInputPort(name="sensor_sample", size=1)

        initial = ExplorationState.initial(self._config)
        self._targets_index = self.DeclareDiscreteState(initial.fingertip_x_FG)
        self._flags_index = self.DeclareDiscreteState([float(f) for f in initial.flags])
        self._touched_index = self.DeclareDiscreteState([float(initial.touched)])
        self._sample_index = self.DeclareDiscreteState([initial.last_sample])
        self.DeclareStateOutputPort("fingertip_targets", self._targets_index)
        self.DeclareStateOutputPort("flags", self._flags_index)
        self.DeclareStateOutputPort("touched", self._touched_index)
        self.DeclarePeriodicUnrestrictedUpdateEvent(
            period_sec=self._config.period, offset_sec=0.0, update=self._update)

    def _update(self, context, state):
        discrete = context.get_discrete_state()
        current = ExplorationState(
            tuple(ExplorationFlag(int(round(f)))
                  for f in discrete.get_vector(self._flags_index).value()),
            discrete.get_vector(self._targets_index).value().copy(),
            discrete.get_vector(self._sample_index).value()[0])
        inputs = ExplorationInputs(
            element_forces=np.stack([p.Eval(context).reshape(self._n, 3)
                                     for p in self._force_ports]),
            displacements=np.stack([p.Eval(context).reshape(self._n, 2)
                                    for p in self._displacement_ports]),
            sample=self._sample_port.Eval(context)[0])
        new, out = exploration_step(current, inputs, self._config)
        groups = state.get_mutable_discrete_state()
        groups.get_mutable_vector(self._targets_index).SetFromVector(out.fingertip_x_FG)
        groups.get_mutable_vector(self._flags_index).SetFromVector(
            [float(f) for f in out.flags])
        groups.get_mutable_vector(self._touched_index).SetFromVector([float(out.touched)])
        groups.get_mutable_vector(self._sample_index).SetFromVector([new.last_sample])


class ExplorationArm(LeafSystem):
    """The arm's side of the exploration, updated every `period` s: hold FG at
    config.p_AG_FG_start until both fingers have touched, then slide it along
    SLIDE_DIRECTION_AG at config.arm_speed for config.explored_length.

    Input port:
        touched (1): the ExplorationController's touched flag.
    Output ports (from discrete state):
        p_AG_FG_desired (3): desired FG origin in AG (m), to the ArmInterface.
        slide_distance (1): distance slid so far (m).
    """

    def __init__(self, config, period=0.025):
        super().__init__()
        self._config = config
        self._touched_port = self.DeclareVectorInputPort(name="touched", size=1)
        self._position_index = self.DeclareDiscreteState(
            np.asarray(config.p_AG_FG_start, dtype=float))
        self._distance_index = self.DeclareDiscreteState(1)
        self._touch_time_index = self.DeclareDiscreteState([np.inf])
        self.DeclareStateOutputPort("p_AG_FG_desired", self._position_index)
        self.DeclareStateOutputPort("slide_distance", self._distance_index)
        self.DeclarePeriodicDiscreteUpdateEvent(period_sec=period, offset_sec=0.0,
                                                update=self._update)

    def _update(self, context, discrete_state):
        t = context.get_time()
        touch_time = context.get_discrete_state(self._touch_time_index).value()[0]
        if np.isinf(touch_time) and self._touched_port.Eval(context)[0] > 0.5:
            touch_time = t
        c = self._config
        p = exploration_arm_path(c.p_AG_FG_start, SLIDE_DIRECTION_AG, c.arm_speed,
                                 t - touch_time, c.explored_length)
        discrete_state.get_mutable_vector(self._position_index).SetFromVector(p)
        discrete_state.get_mutable_vector(self._distance_index).SetFromVector(
            [np.linalg.norm(p - np.asarray(c.p_AG_FG_start))])
        discrete_state.get_mutable_vector(self._touch_time_index).SetFromVector(
            [touch_time])
