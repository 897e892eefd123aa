"""The arm side of the grasp-move-release handshake (seed 000 §IV steps 1-6, Tables 1-2):
a task-space planner that moves the FG origin through the Table 1 waypoints in AG at
constant speed, waiting on the finger controller's status where the paper does.

Phases (ArmPhase) and their motion, speed and command to the fingers:
    MOVE1         initial -> A          fast   NONE
    MOVE2         A -> grasping point   slow   NONE
    WAIT_GRASP    hold                         START_GRASP, until GRASPING_ENDED
    MOVE3         grasping point -> A   slow   NONE (lift)
    MOVE4         A -> B                fast   NONE
    MOVE5         B -> C                slow   START_RELEASE (descend to the ground)
    WAIT_RELEASE  hold (at C, or where LOOSENING came)   START_RELEASE
    MOVE6         -> B                  slow   RETURN, after RELEASE_ENDED
    DONE          hold at B                    RETURN
    HALTED        hold where the finger EMERGENCY_STOP or CARRY_CONTACT came   NONE
    CARRY         hold at B with the object (config.release False: the grasp-and-hold
                  experiments)                 NONE
    SET_DOWN      -> grasping point     slow   NONE, after the finger's PIVOTING (re-grasp)
    REGRASP_OPEN  hold                         REGRASP, until REGRASP_OPENED
    SHIFT         -> grasping point + the finger's grasp offset   fast   NONE
                  (the hand is open and moves along the faces it grasped)
                  (then WAIT_GRASP: the grasp starts again)
The grasping point is p_AG_grasp plus the finger controller's grasp offset (its input
port; zero until a re-grasp moves it).
Each phase moves at most speed x period per tick and snaps to its waypoint on arrival,
so a waypoint is reached within one period of distance / speed.
"""

import dataclasses as dc
import enum
import math
from typing import NamedTuple

import numpy as np

from tactile_drake.control.handshake import ArmCommand, FingerStatus
from tactile_drake.control.periodic_step import PeriodicStep


class ArmPhase(enum.IntEnum):
    MOVE1 = 0
    MOVE2 = 1
    WAIT_GRASP = 2
    MOVE3 = 3
    MOVE4 = 4
    MOVE5 = 5
    WAIT_RELEASE = 6
    MOVE6 = 7
    DONE = 8
    HALTED = 9
    CARRY = 10  # holding the object at B, when the config says not to release
    SET_DOWN = 11  # lowering a turning object back to where it was grasped
    REGRASP_OPEN = 12  # holding still while the fingers open beside it
    SHIFT = 13  # moving the open hand to the grasp point moved toward the centre of mass


PHASE_COMMAND = {
    ArmPhase.MOVE1: ArmCommand.NONE,
    ArmPhase.MOVE2: ArmCommand.NONE,
    ArmPhase.WAIT_GRASP: ArmCommand.START_GRASP,
    ArmPhase.MOVE3: ArmCommand.NONE,
    ArmPhase.MOVE4: ArmCommand.NONE,
    ArmPhase.MOVE5: ArmCommand.START_RELEASE,
    ArmPhase.WAIT_RELEASE: ArmCommand.START_RELEASE,
    ArmPhase.MOVE6: ArmCommand.RETURN,
    ArmPhase.DONE: ArmCommand.RETURN,
    ArmPhase.HALTED: ArmCommand.NONE,
    ArmPhase.CARRY: ArmCommand.NONE,
    ArmPhase.SET_DOWN: ArmCommand.NONE,
    ArmPhase.REGRASP_OPEN: ArmCommand.REGRASP,
    ArmPhase.SHIFT: ArmCommand.NONE,
}


@dc.dataclass
class ArmTrajectoryConfig:
    """Waypoints of the FG origin in AG (m; seed 000 Table 1, x_AG down along gravity),
    speeds (m/s; Table 2: MOVE1, 4 fast, MOVE2, 3, 5, 6 slow) and the period (s)."""
    p_AG_initial: list[float] = dc.field(default_factory=lambda: [0.180, 0.250, -0.100])
    p_AG_A: list[float] = dc.field(default_factory=lambda: [0.185, 0.250, -0.165])
    p_AG_grasp: list[float] = dc.field(default_factory=lambda: [0.220, 0.250, -0.200])
    p_AG_B: list[float] = dc.field(default_factory=lambda: [0.180, 0.250, -0.100])
    p_AG_C: list[float] = dc.field(default_factory=lambda: [0.230, 0.250, -0.100])
    fast_speed: float = 0.0065
    slow_speed: float = 0.002
    period: float = 0.025
    release: bool = True  # False: carry the object at B (grasp-and-hold experiments)

    def __post_init__(self):
        self.validate()

    def validate(self):
        """Raise ValueError naming the first bad field (also after YAML loading, which
        sets fields one by one)."""
        for name in ("p_AG_initial", "p_AG_A", "p_AG_grasp", "p_AG_B", "p_AG_C"):
            p = np.asarray(getattr(self, name), dtype=float)
            if p.shape != (3,) or not np.all(np.isfinite(p)):
                raise ValueError(f"arm trajectory: {name} must be 3 finite numbers (m), "
                                 f"got {getattr(self, name)}")
        for name in ("fast_speed", "slow_speed", "period"):
            if not getattr(self, name) > 0:
                raise ValueError(f"arm trajectory: {name} must be > 0, got "
                                 f"{getattr(self, name)}")

    def motion(self, phase, grasp_offset_AG=(0.0, 0.0, 0.0)):
        """(waypoint (3,) m, speed m/s) of a moving phase; the grasping point is moved by
        grasp_offset_AG (3,) m."""
        waypoint, speed = MOTION[phase]
        if waypoint == "p_AG_grasp":
            waypoint = np.asarray(self.p_AG_grasp, dtype=float) + np.asarray(grasp_offset_AG)
        else:
            waypoint = getattr(self, waypoint)
        return np.asarray(waypoint, dtype=float), getattr(self, speed)


# The waypoint and speed of each moving phase, by ArmTrajectoryConfig field.
MOTION = {
    ArmPhase.MOVE1: ("p_AG_A", "fast_speed"),
    ArmPhase.MOVE2: ("p_AG_grasp", "slow_speed"),
    ArmPhase.SET_DOWN: ("p_AG_grasp", "slow_speed"),
    ArmPhase.SHIFT: ("p_AG_grasp", "fast_speed"),
    ArmPhase.MOVE3: ("p_AG_A", "slow_speed"),
    ArmPhase.MOVE4: ("p_AG_B", "fast_speed"),
    ArmPhase.MOVE5: ("p_AG_C", "slow_speed"),
    ArmPhase.MOVE6: ("p_AG_B", "slow_speed"),
}


# The phase after a move arrives at its waypoint.
NEXT_PHASE = {
    ArmPhase.MOVE1: ArmPhase.MOVE2,
    ArmPhase.MOVE2: ArmPhase.WAIT_GRASP,
    ArmPhase.MOVE3: ArmPhase.MOVE4,
    ArmPhase.MOVE4: ArmPhase.MOVE5,
    ArmPhase.MOVE5: ArmPhase.WAIT_RELEASE,
    ArmPhase.MOVE6: ArmPhase.DONE,
    ArmPhase.SET_DOWN: ArmPhase.REGRASP_OPEN,
    ArmPhase.SHIFT: ArmPhase.WAIT_GRASP,
}


def move_toward(p, target, max_step):
    """Straight-line step of at most max_step (m) from p toward target: (p_new, arrived)."""
    offset = np.asarray(target, float) - p
    distance = math.sqrt(offset.dot(offset))  # np.linalg.norm's sum, without its checks
    if distance <= max_step:
        return np.array(target, dtype=float), True
    return p + offset * (max_step / distance), False


def arm_step(phase, p_AG_FG, finger_status, config, grasp_offset_AG=(0.0, 0.0, 0.0)):
    """One tick of the planner: (phase, p_AG_FG (3,) m) -> the next (phase, p_AG_FG);
    grasp_offset_AG (3,) m: the finger controller's move of the grasping point.

    The status is acted on before moving, so the arm stops on the tick it reads
    LOOSENING and starts MOVE3 / MOVE6 / SET_DOWN / SHIFT on the tick it reads
    GRASPING_ENDED / RELEASE_ENDED / PIVOTING / REGRASP_OPENED.
    """
    if finger_status in (FingerStatus.EMERGENCY_STOP, FingerStatus.CARRY_CONTACT):
        return ArmPhase.HALTED, p_AG_FG
    if phase == ArmPhase.WAIT_GRASP and finger_status == FingerStatus.GRASPING_ENDED:
        phase = ArmPhase.MOVE3
    elif phase in (ArmPhase.MOVE3, ArmPhase.MOVE4) and finger_status == FingerStatus.PIVOTING:
        phase = ArmPhase.SET_DOWN
    elif phase == ArmPhase.REGRASP_OPEN and finger_status == FingerStatus.REGRASP_OPENED:
        phase = ArmPhase.SHIFT
    elif phase in (ArmPhase.MOVE5, ArmPhase.WAIT_RELEASE):
        if finger_status == FingerStatus.RELEASE_ENDED:
            phase = ArmPhase.MOVE6
        elif finger_status == FingerStatus.LOOSENING:
            phase = ArmPhase.WAIT_RELEASE
    if phase not in NEXT_PHASE:
        return phase, p_AG_FG
    target, speed = config.motion(phase, grasp_offset_AG)
    p_new, arrived = move_toward(p_AG_FG, target, speed * config.period)
    if not arrived:
        return phase, p_new
    if phase == ArmPhase.MOVE4 and not config.release:
        return ArmPhase.CARRY, p_new
    return NEXT_PHASE[phase], p_new


class ArmTrajectoryState(NamedTuple):
    """The planner's state: its phase and the desired FG origin p_AG_FG (3,) m."""
    phase: ArmPhase
    p_AG_FG: np.ndarray


class ArmTrajectory(PeriodicStep):
    """Task-space arm planner, updated every config.period s (seed 000: 25 ms).

    Input ports:
        finger_status (1): FingerStatus from the FingerController.
        grasp_offset_AG (3): the FingerController's move of the grasping point (m).
    Output ports (latched from the ArmTrajectoryState):
        p_AG_FG_desired (3): desired FG origin in AG (m); the station's IK maps it to
            arm joint targets, keeping the holding orientation.
        arm_command (1): ArmCommand, to the FingerController.
        phase (1): ArmPhase.
    """

    def __init__(self, config=None):
        self._config = config if config is not None else ArmTrajectoryConfig()
        super().__init__(
            self._config.period,
            ArmTrajectoryState(ArmPhase.MOVE1,
                               np.asarray(self._config.p_AG_initial, dtype=float)),
            outputs={"p_AG_FG_desired": lambda s: s.p_AG_FG,
                     "arm_command": lambda s: [float(PHASE_COMMAND[s.phase])],
                     "phase": lambda s: [float(s.phase)]})
        self._status_port = self.DeclareVectorInputPort(name="finger_status", size=1)
        self._offset_port = self.DeclareVectorInputPort(name="grasp_offset_AG", size=3)

    def next_state(self, context, state):
        status = FingerStatus.from_port_value(self._status_port.Eval(context)[0])
        offset = self._offset_port.Eval(context)
        return ArmTrajectoryState(*arm_step(*state, status, self._config, offset))
