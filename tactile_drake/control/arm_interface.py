"""The joint-level side of the controllers: task-space targets → joint targets through
the closed-form IK, and the measured quantities the finger controller needs from the arm
(R_AG_FG of seed 000 eq. 10, the finger joint angles of eqs. 5-9).

The desired-state output feeds the plant's PD actuators, so it comes from discrete state
updated every 25 ms; each part of the IK (the arm's, each finger's) runs only when its own
target changed (the arm moves while the fingers hold, and the reverse). The measured outputs are computed on demand, i.e. only when the 25 ms finger
controller reads them.
"""

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from tactile_drake.arm import geometry as geo
from tactile_drake.arm.frames import R_y, R_z
from tactile_drake.arm.kinematics import R_AG_FG_GRASP, arm_ik, finger_ik, joint_targets

NUM_JOINTS = len(geo.ALL_JOINTS)
_ZERO_VELOCITIES = np.zeros(NUM_JOINTS)


def joint_slice(names):
    """The slice of a joint vector in arm_geometry.ALL_JOINTS order (the plant's arm
    positions, or velocities) holding the consecutive joints `names`."""
    start = geo.ALL_JOINTS.index(names[0])
    if geo.ALL_JOINTS[start:start + len(names)] != tuple(names):
        raise ValueError(f"joints {names} are not consecutive in {geo.ALL_JOINTS}")
    return slice(start, start + len(names))


# Named views of the arm's q (and of the logged `plant.arm_state`, q then v).
ARM_Q = joint_slice(geo.ARM_JOINTS)
FINGER_Q = {k: joint_slice(geo.finger_joint_names(k)) for k in geo.FINGER_NAMES}
FINGERS_Q = joint_slice(sum((geo.finger_joint_names(k) for k in geo.FINGER_NAMES), ()))


_R_AG_TORSO = geo.R_TORSO_AG.T
_R_HAND_FG = np.diag([1.0, -1.0, -1.0])  # R_x(pi)


def R_AG_FG_from_arm_joints(q_arm):
    """R_AG_FG from the 5 arm joint angles (closed-form forward kinematics):
    R_T_hand = R_z(yaw) R_y(-(pitch sum)) R_z(roll), R_hand_FG = R_x(pi)."""
    yaw, pitch_1, pitch_2, pitch_3, roll = q_arm
    p = -(pitch_1 + pitch_2 + pitch_3)  # the pitch joints turn about -y
    return _R_AG_TORSO @ R_z(yaw) @ R_y(p) @ R_z(roll) @ _R_HAND_FG


class ArmInterface(LeafSystem):
    """Inputs: `p_AG_FG_desired` (3, m), `fingertip_targets` (2, signed x_FG of the dome
    centres, m), `arm_state` (22: the arm's q then v from the plant).
    Outputs: `desired_state` (22: q targets in arm_geometry.ALL_JOINTS order, zero
    velocities; discrete state, every `period` s), `R_AG_FG` (9, row-major, measured),
    `finger_joint_angles` (6, measured, finger 1 then 2)."""

    def __init__(self, initial_p_AG_FG, initial_half_widths, period=0.025):
        super().__init__()
        self._p_port = self.DeclareVectorInputPort(name="p_AG_FG_desired", size=3)
        self._targets_port = self.DeclareVectorInputPort(name="fingertip_targets", size=2)
        self._state_port = self.DeclareVectorInputPort(name="arm_state",
                                                       size=2 * NUM_JOINTS)
        q0 = joint_targets(np.asarray(initial_p_AG_FG), *initial_half_widths)
        self._desired_index = self.DeclareDiscreteState(
            np.concatenate([q0, np.zeros(NUM_JOINTS)]))
        # The last IK solved, as a whole and by part: (target, result) pairs, facts of
        # pure functions, so they hold in any context. The whole is keyed by the bytes
        # of its targets; the arm's by those of p, a finger's by its half width (its
        # sign of zero cannot change finger_ik's result, which subtracts from it).
        self._last_ik = (None, None)
        self._last_parts = [(None, None)] * 3
        self.DeclarePeriodicDiscreteUpdateEvent(period_sec=period, offset_sec=0.0,
                                                update=self._update)
        self.DeclareStateOutputPort("desired_state", self._desired_index)
        self.DeclareVectorOutputPort("R_AG_FG", 9, self.CalcR_AG_FG)
        self.DeclareVectorOutputPort("finger_joint_angles", 6, self.CalcFingerJointAngles)

    def _update(self, context, discrete_state):
        p, targets = self._p_port.Eval(context), self._targets_port.Eval(context)
        p_key = p.tobytes()
        key = p_key + targets.tobytes()
        last_key, desired = self._last_ik
        if key != last_key:
            # joint_targets(p, x1, -x2, R_AG_FG_GRASP) then zero velocities, by part.
            x1, x2 = targets.tolist()
            parts = self._last_parts
            if parts[0][0] != p_key:
                parts[0] = (p_key, arm_ik(p, R_AG_FG_GRASP))
            for k, half_width in ((1, x1), (2, -x2)):
                if parts[k][0] != half_width:
                    parts[k] = (half_width, finger_ik(half_width))
            desired = np.concatenate([parts[0][1], parts[1][1], parts[2][1],
                                      _ZERO_VELOCITIES])
            self._last_ik = (key, desired)
        discrete_state.get_mutable_vector(self._desired_index).SetFromVector(desired)

    def CalcR_AG_FG(self, context, output: BasicVector):
        q = self._state_port.Eval(context)[ARM_Q]
        output.SetFromVector(R_AG_FG_from_arm_joints(q).reshape(-1))

    def CalcFingerJointAngles(self, context, output: BasicVector):
        output.SetFromVector(self._state_port.Eval(context)[FINGERS_Q])
