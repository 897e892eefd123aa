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
"""

import dataclasses as dc
import enum

import numpy as np

from tactile_drake.arm import geometry as geo
from tactile_drake.control.finger_controller import CLOSING_DIRECTION_FG
from tactile_drake.control.periodic_step import PeriodicStep
from tactile_drake.ranges import Range, check_fields, listed, positive, ranged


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
        separation minus 2 dome_radius. 0: seed 002's "minimum width at 10 mm at which
        the fingers stop" read as each dome centre 10 mm (= dome_radius) from the
        hand's centre line, as its Fig. 7 shows: at the concave peak the dome centres
        sit just outside it (x 12.72 and -10.99 mm). Read as a 10 mm surface gap
        (centres 30 mm apart), that stop would have held Fig. 7's fingers 6.3 mm
        wider than they went (23.7 mm apart).
    initial_fingertip_x_FG: dome-centre x_FG of fingers 1, 2 at the start.
    """
    period: float = ranged(0.025, 0.001, 1.0, "s")
    lower_force: float = positive(0.08, 10.0, "N")
    upper_force: float = positive(0.2, 10.0, "N")
    touch_displacement: float = positive(0.004e-3, 1e-3, "m")
    repush_speed: float = positive(0.001, 0.05, "m/s")
    approach_speed: float = positive(0.001, 0.05, "m/s")
    min_width: float = ranged(0.0, 0, 0.2, "m")
    dome_radius: float = positive(geo.DOME_RADIUS, 0.05, "m")
    initial_fingertip_x_FG: list[float] = listed([0.035, -0.035], Range(-0.1, 0.1, "m"), 2,
                                                 names="[finger 1, finger 2] x_FG")

    def __post_init__(self):
        self.validate()

    def validate(self):
        """Raise ScenarioError naming the first field outside its range, ValueError for
        the first rule joining fields that fails (also after YAML loading, which sets
        fields one by one)."""
        check_fields(self, "exploration.controller")
        if not self.lower_force < self.upper_force:
            raise ValueError("exploration: need lower_force F1 < upper_force F2, got "
                             f"{self.lower_force} >= {self.upper_force}")
        x1, x2 = self.initial_fingertip_x_FG
        if not surface_gap(x1, x2, self.dome_radius) >= self.min_width:
            raise ValueError("exploration: initial_fingertip_x_FG must put finger 1 on "
                             "the +x side of finger 2 with the dome surfaces at least "
                             f"min_width = {self.min_width} m apart, got {(x1, x2)}")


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


def regulation_flag(normal_force, config):
    """CLOSE, HOLD or OPEN for a touched finger's total normal force F_k (N)."""
    if normal_force > config.upper_force:
        return ExplorationFlag.OPEN
    if normal_force > config.lower_force:
        return ExplorationFlag.HOLD
    return ExplorationFlag.CLOSE


_CLOSING_DIRECTION = tuple(CLOSING_DIRECTION_FG.tolist())


def exploration_step(state, inputs, config):
    """One tick: returns the next ExplorationState."""
    dt = config.period
    new_sample = inputs.sample != state.last_sample
    # F_k (N): each finger's total_normal_force, both in one reduction (the same sums).
    forces = np.asarray(inputs.element_forces)[:, :, 2].sum(axis=1).tolist()

    def displacement(k):  # finger k's largest element |d_i| (m); read only to touch
        d = inputs.displacements[k]
        return np.hypot(d[:, 0], d[:, 1]).max()

    # Two fingers: plain floats, the same IEEE operations numpy did on (2,) arrays; at
    # 40 Hz, from a cold cache, numpy's per-call cost was what the tick paid.
    flags, close = [], [0.0, 0.0]  # close: distance toward the object this tick (m)
    for k in range(2):
        touched = (state.flags[k] != ExplorationFlag.APPROACH
                   or forces[k] > config.lower_force
                   or (new_sample and displacement(k) > config.touch_displacement))
        if touched:
            flags.append(regulation_flag(forces[k], config))
            close[k] = FLAG_CLOSING_SPEED_SIGN[flags[k]] * config.repush_speed * dt
        else:
            flags.append(ExplorationFlag.APPROACH)
            close[k] = config.approach_speed * dt

    # The closing fingers share what is left above min_width, in proportion.
    x1, x2 = state.fingertip_x_FG.tolist()
    closing = [max(c, 0.0) for c in close]
    allowance = max(surface_gap(x1, x2, config.dome_radius) - config.min_width, 0.0)
    total = closing[0] + closing[1]
    if total > allowance:
        close = [c * allowance / total if c > 0.0 else c for c in close]
    d1, d2 = _CLOSING_DIRECTION
    x = np.array([x1 + d1 * close[0], x2 + d2 * close[1]])
    return ExplorationState(tuple(flags), x, inputs.sample)


class ExplorationController(PeriodicStep):
    """Both fingers' exploration controller, updated every config.period s (25 ms).

    Args:
        config: ExplorationConfig.
        num_elements: N, sensing elements per fingertip (41).
    Input ports (k = 1, 2):
        finger{k}_element_forces (3N): measured forces, row-major (N, 3), (F_x, F_y, F_z) N.
        finger{k}_displacements (2N): centroid displacement per sample, row-major (N, 2)
            along the element's x_E, y_E (m).
        sensor_sample (1): the sensor's sample index or sample time.
    Output ports (latched from the ExplorationState):
        fingertip_targets (2): target dome-centre x_FG of fingers 1, 2 (m).
        flags (2): ExplorationFlag of fingers 1, 2.
        touched (1): 1 once both fingers have touched, else 0.
    """

    def __init__(self, config=None, num_elements=41):
        self._config = config if config is not None else ExplorationConfig()
        super().__init__(self._config.period, ExplorationState.initial(self._config),
                         outputs={"fingertip_targets": lambda s: s.fingertip_x_FG,
                                  "flags": lambda s: [float(f) for f in s.flags],
                                  "touched": lambda s: [float(s.touched)]})
        self._force_ports = [self.DeclareVectorInputPort(
            name=f"finger{k}_element_forces", size=3 * num_elements)
            for k in geo.FINGER_NAMES]
        self._displacement_ports = [self.DeclareVectorInputPort(
            name=f"finger{k}_displacements", size=2 * num_elements)
            for k in geo.FINGER_NAMES]
        self._sample_port = self.DeclareVectorInputPort(name="sensor_sample", size=1)
        n = num_elements
        self._readers = {  # ExplorationInputs' fields: (ports, convert)
            "element_forces": (self._force_ports, lambda *f: np.array(f).reshape(2, n, 3)),
            "displacements": (self._displacement_ports,
                              lambda *d: np.array(d).reshape(2, n, 2)),
            "sample": ((self._sample_port,), lambda v: v[0])}

    def next_state(self, context, state):
        # Through recorded_inputs: a tick between samples with both fingers holding
        # (most of a run) gives the same state, so the ticks after it are skipped until
        # a sample arrives (periodic_step.py).
        return exploration_step(state, self.recorded_inputs(context, self._readers),
                                self._config)
