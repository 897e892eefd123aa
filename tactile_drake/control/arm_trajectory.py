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
    HALTED        hold where the finger EMERGENCY_STOP (the F2 stop or the force
                  guard's halt) or CARRY_CONTACT came   NONE
    CARRY         hold at B with the object (config.release False: the grasp-and-hold
                  experiments)                 NONE
    SET_DOWN      -> grasping point     slow   NONE, after the finger's PIVOTING (re-grasp)
    REGRASP_OPEN  hold                         REGRASP, until REGRASP_OPENED
                  (also from WAIT_GRASP on PIVOTING: the grasp ended off the object's
                  middle, the fingers' centring)
    SHIFT         -> grasping point + the finger's grasp offset   fast   NONE
                  (the hand is open and moves along the faces it grasped)
                  (then WAIT_GRASP: the grasp starts again)
    BACK_OFF      -> carry_back_off back along the carry    slow   AVOID, after the
                  finger's CARRY_RAISE in MOVE3 / MOVE4 (the carried object met something)
    RAISE         -> carry_raise_step up                    slow   AVOID
                  (then the move it left, to its waypoint raised by every raise so far;
                  a raise past max_carry_raise halts instead)
A too heavy object (the finger's TOO_HEAVY) is set down as a turning one (SET_DOWN,
REGRASP_OPEN); the finger's GAVE_UP, like GRIP_LOST, halts the arm.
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
from tactile_drake.ranges import Range, check_fields, chosen, listed, positive, ranged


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
    BACK_OFF = 14  # backing off along the carry after the object met something
    RAISE = 15  # raising the carry over what it met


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
    ArmPhase.BACK_OFF: ArmCommand.AVOID,
    ArmPhase.RAISE: ArmCommand.AVOID,
}
# Finger statuses that halt the arm where it is, in any phase.
HALTING_STATUSES = (FingerStatus.EMERGENCY_STOP, FingerStatus.CARRY_CONTACT,
                    FingerStatus.GRIP_LOST, FingerStatus.GAVE_UP)
# Finger statuses on which the carry sets the object back down at the grasp point.
SET_DOWN_STATUSES = (FingerStatus.PIVOTING, FingerStatus.TOO_HEAVY)


# The papers' carry (Table 1's A and B; with the finger controller's PAPER_RULES the
# `paper` preset).
PAPER_CARRY = {"carry_lift": 0.0}

_POSITION = Range(-1.0, 1.0, "m")  # a waypoint coordinate in AG
_XYZ = "[x, y, z]"


@dc.dataclass
class ArmTrajectoryConfig:
    """Waypoints of the FG origin in AG (m; seed 000 Table 1, x_AG down along gravity),
    speeds (m/s; Table 2: MOVE1, 4 fast, MOVE2, 3, 5, 6 slow) and the period (s)."""
    p_AG_initial: list[float] = listed([0.180, 0.250, -0.100], _POSITION, 3, names=_XYZ)
    p_AG_A: list[float] = listed([0.185, 0.250, -0.165], _POSITION, 3, names=_XYZ)
    p_AG_grasp: list[float] = listed([0.220, 0.250, -0.200], _POSITION, 3, names=_XYZ)
    p_AG_B: list[float] = listed([0.180, 0.250, -0.100], _POSITION, 3, names=_XYZ)
    p_AG_C: list[float] = listed([0.230, 0.250, -0.100], _POSITION, 3, names=_XYZ)
    fast_speed: float = positive(0.0065, 0.1, "m/s")
    slow_speed: float = positive(0.002, 0.1, "m/s")
    period: float = ranged(0.025, 0.001, 1.0, "s")
    # False: carry the object at B (grasp-and-hold experiments).
    release: bool = chosen(True, (True, False))
    # A carry contact with the finger's carry_contact=raise: back off this far along the
    # carry, raise it by a step, go on; at most max_carry_raise above A and B in all.
    # At B the hand reaches x_AG = 0.01 (230 mm above the floor), 170 mm above B.
    carry_back_off: float = positive(0.010, 0.05, "m")
    carry_raise_step: float = positive(0.015, 0.05, "m")
    max_carry_raise: float = ranged(0.090, 0.0, 0.2, "m")
    # A and B raised this far above Table 1's (0: the papers'): Table 1 lifts the object
    # 40 mm, so anything higher on the way (a place table above 40 mm) is met edge on by
    # the carried object's side, where slip does not show it; 30 mm more carries the
    # object's foot 70 mm above its floor. The descent to C starts that much higher.
    carry_lift: float = ranged(0.030, 0.0, 0.1, "m")

    def __post_init__(self):
        self.validate()

    def validate(self):
        """Raise ScenarioError naming the first field outside its range (also after YAML
        loading, which sets fields one by one)."""
        check_fields(self, "arm_trajectory")

    def motion(self, phase, grasp_offset_AG=(0.0, 0.0, 0.0), carry=None):
        """(waypoint (3,) m, speed m/s) of a moving phase; the grasping point is moved by
        grasp_offset_AG (3,) m, A and B raised by carry_lift, carry.raised (m;
        RAISED_MOVES) and the grasp point's move up, and BACK_OFF / RAISE go to
        carry.target."""
        waypoint, speed = MOTION[phase]
        if waypoint == "carry.target":
            waypoint = carry.target
        elif waypoint == "p_AG_grasp":
            waypoint = np.asarray(self.p_AG_grasp, dtype=float) + np.asarray(grasp_offset_AG)
        elif phase in RAISED_MOVES and self.carry_lift + _raised(carry, grasp_offset_AG):
            waypoint = np.asarray(getattr(self, waypoint), dtype=float) - np.array(
                [self.carry_lift + _raised(carry, grasp_offset_AG), 0.0, 0.0])  # up: -x_AG
        else:
            waypoint = getattr(self, waypoint)
        return np.asarray(waypoint, dtype=float), getattr(self, speed)


def _raised(carry, grasp_offset_AG):
    """How far (m) the carry's waypoints A and B are raised: by the raises over what the
    carry met, and by a grasp point moved up (a negative x_AG offset: the object, held
    higher up, is carried as high as planned)."""
    raised = carry.raised if carry is not None else 0.0
    return raised - grasp_offset_AG[0] if grasp_offset_AG[0] < 0.0 else raised


# The moves to the carry's waypoints, raised once the carry went over something (MOVE6
# returns to B over what the object was set down on).
RAISED_MOVES = (ArmPhase.MOVE3, ArmPhase.MOVE4, ArmPhase.MOVE6)


class CarryRaise(NamedTuple):
    """How the carry goes over what it met: raised, m above the planned carry so far;
    resume, the move to go on with; target (3,) m, the BACK_OFF or RAISE waypoint."""
    raised: float = 0.0
    resume: int = ArmPhase.MOVE4
    target: np.ndarray = None


NO_RAISE = CarryRaise()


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
    ArmPhase.BACK_OFF: ("carry.target", "slow_speed"),
    ArmPhase.RAISE: ("carry.target", "slow_speed"),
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
    ArmPhase.BACK_OFF: ArmPhase.RAISE,
    ArmPhase.RAISE: ArmPhase.MOVE4,  # or MOVE3: the move it left (CarryRaise.resume)
}


def move_toward(p, target, max_step):
    """Straight-line step of at most max_step (m) from p toward target: (p_new, arrived)."""
    offset = np.asarray(target, float) - p
    distance = math.sqrt(offset.dot(offset))  # np.linalg.norm's sum, without its checks
    if distance <= max_step:
        return np.array(target, dtype=float), True
    return p + offset * (max_step / distance), False


def arm_step(phase, p_AG_FG, finger_status, config, grasp_offset_AG=(0.0, 0.0, 0.0),
             carry=NO_RAISE):
    """One tick of the planner: (phase, p_AG_FG (3,) m, carry) -> the next (phase,
    p_AG_FG, carry: CarryRaise); grasp_offset_AG (3,) m: the finger controller's move
    of the grasping point.

    The status is acted on before moving, so the arm stops on the tick it reads
    LOOSENING and starts MOVE3 / MOVE6 / SET_DOWN / SHIFT / BACK_OFF on the tick it reads
    GRASPING_ENDED / RELEASE_ENDED / PIVOTING or TOO_HEAVY / REGRASP_OPENED /
    CARRY_RAISE.
    """
    if finger_status in HALTING_STATUSES:
        return ArmPhase.HALTED, p_AG_FG, carry
    carrying = phase in (ArmPhase.MOVE3, ArmPhase.MOVE4)
    if phase == ArmPhase.WAIT_GRASP and finger_status == FingerStatus.GRASPING_ENDED:
        phase = ArmPhase.MOVE3
    elif phase == ArmPhase.WAIT_GRASP and finger_status == FingerStatus.PIVOTING:
        phase = ArmPhase.REGRASP_OPEN  # the grasp ended off the middle; at the point already
    elif carrying and finger_status in SET_DOWN_STATUSES:
        phase = ArmPhase.SET_DOWN
    elif carrying and finger_status == FingerStatus.CARRY_RAISE:
        if carry.raised + config.carry_raise_step > config.max_carry_raise + 1e-12:
            return ArmPhase.HALTED, p_AG_FG, carry
        ahead = config.motion(phase, grasp_offset_AG, carry)[0] - p_AG_FG
        norm = math.sqrt(ahead.dot(ahead))
        back = p_AG_FG - config.carry_back_off * (ahead / norm if norm > 0 else ahead)
        phase, carry = ArmPhase.BACK_OFF, carry._replace(resume=int(phase), target=back)
    elif phase == ArmPhase.REGRASP_OPEN and finger_status == FingerStatus.REGRASP_OPENED:
        phase = ArmPhase.SHIFT
    elif phase in (ArmPhase.MOVE5, ArmPhase.WAIT_RELEASE):
        if finger_status == FingerStatus.RELEASE_ENDED:
            phase = ArmPhase.MOVE6
        elif finger_status == FingerStatus.LOOSENING:
            phase = ArmPhase.WAIT_RELEASE
    if phase not in NEXT_PHASE:
        return phase, p_AG_FG, carry
    target, speed = config.motion(phase, grasp_offset_AG, carry)
    p_new, arrived = move_toward(p_AG_FG, target, speed * config.period)
    if not arrived:
        return phase, p_new, carry
    if phase == ArmPhase.BACK_OFF:
        up = p_new - np.array([config.carry_raise_step, 0.0, 0.0])  # up is -x_AG
        return ArmPhase.RAISE, p_new, carry._replace(target=up)
    if phase == ArmPhase.RAISE:
        return ArmPhase(carry.resume), p_new, CarryRaise(
            carry.raised + config.carry_raise_step, carry.resume)
    if phase == ArmPhase.MOVE4 and not config.release:
        return ArmPhase.CARRY, p_new, carry
    return NEXT_PHASE[phase], p_new, carry


class ArmTrajectoryState(NamedTuple):
    """The planner's state: its phase, the desired FG origin p_AG_FG (3,) m and how the
    carry goes over what it met (CarryRaise)."""
    phase: ArmPhase
    p_AG_FG: np.ndarray
    carry: CarryRaise = NO_RAISE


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
        phase, p_AG_FG, carry = state
        return ArmTrajectoryState(*arm_step(phase, p_AG_FG, status, self._config, offset,
                                            carry))
