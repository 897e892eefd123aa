"""Messages between the arm and finger controllers (seed 000 §IV steps 1-6, Fig. 6).

Both controllers publish their message as a 1-element vector output port holding the
enum's integer value in discrete state; read one with `FingerStatus.from_port_value` /
`ArmCommand.from_port_value`.

Sequence of one transfer:
    arm  NONE (MOVE1 initial->A, MOVE2 A->grasp point)
    arm  START_GRASP                     finger STANDBY -> GRASPING
                                         finger GRASPING_ENDED   (grip force reached)
    arm  NONE (MOVE3 lift, MOVE4 ->B)
    arm  START_RELEASE (MOVE5 B->C)      finger RELEASING        (watching slip in AG)
                                         finger LOOSENING        (-x_AG slip: opening;
                                          seed 000's stand-by instruction to the arm)
    arm  holds position
                                         finger RELEASE_ENDED
    arm  RETURN (MOVE6 ->B)              finger STANDBY
A finger EMERGENCY_STOP (grip force reached F2, or after the grasp, force_guard=halt,
reached F2 - force_limit_margin) makes the arm hold where it is.
A finger CARRY_CONTACT (carry_contact=stop: the object met something while lifted or
carried to B) makes the arm hold where it is too: a blocked transfer.
A re-grasp (pivot=regrasp: the object turns in the pinch while lifted):
                                         finger PIVOTING          (holding it)
    arm  NONE (SET_DOWN: back to the grasp point)
    arm  REGRASP                         finger PIVOTING          (opening)
                                         finger REGRASP_OPENED    (grasp offset moved)
    arm  NONE (SHIFT: to the grasp point moved by the finger's grasp offset)
    arm  START_GRASP                     finger GRASPING ...      (as above)
A too heavy object (too_heavy=set_down: it slides in the grip at the force cap):
                                         finger TOO_HEAVY         (holding it)
    arm  NONE (SET_DOWN: back to the grasp point)
    arm  REGRASP                         finger TOO_HEAVY         (opening)
                                         finger GAVE_UP           (open beside it)
    arm  holds where it is
A carry contact with carry_contact=raise:
                                         finger CARRY_RAISE       (holding it)
    arm  AVOID (BACK_OFF along the carry, RAISE it)   finger GRASPING_ENDED (holding)
    arm  NONE (the carry goes on, raised)
A finger GRIP_LOST (grip_lost=stop: the object left the fingers) makes the arm hold
where it is.
"""

import enum


class _PortEnum(enum.IntEnum):
    @classmethod
    def from_port_value(cls, value):
        """The member whose integer value is `value` (a float read from a port)."""
        try:  # a port holds a member's value exactly: a dict look-up, cheaper than cls(...)
            return _BY_PORT_VALUE[cls][value]
        except KeyError:
            return cls(int(round(float(value))))


class FingerStatus(_PortEnum):
    """Finger controller -> arm controller."""
    STANDBY = 0
    GRASPING = 1
    GRASPING_ENDED = 2
    RELEASING = 3
    LOOSENING = 4
    RELEASE_ENDED = 5
    EMERGENCY_STOP = 6
    CARRY_CONTACT = 7
    PIVOTING = 8
    REGRASP_OPENED = 9
    TOO_HEAVY = 10
    GAVE_UP = 11
    GRIP_LOST = 12
    CARRY_RAISE = 13


class ArmCommand(_PortEnum):
    """Arm controller -> finger controller."""
    NONE = 0
    START_GRASP = 1
    START_RELEASE = 2
    RETURN = 3
    REGRASP = 4
    AVOID = 5


_BY_PORT_VALUE = {cls: {float(member): member for member in cls}
                  for cls in (FingerStatus, ArmCommand)}
