"""The arm's side of the exploration of seed 002: hold the hand still until both fingers
have touched the object, then slide it along the object at constant speed."""

import numpy as np
from pydrake.systems.framework import LeafSystem

# The arm slides the hand along -z_AG: the fingers close along x_FG = y_AG in the grasp
# posture (kinematics.R_AG_FG_GRASP), so the object's width lies along y_AG and its
# length along z_AG.
SLIDE_DIRECTION_AG = (0.0, 0.0, -1.0)


class ArmPath:
    """Point moving from start_p_AG (3,) along direction_AG (3,, any non-zero length) at
    speed (m/s), held at the start for t < 0 and after max_distance (m); checked once,
    evaluated by calling it with t (s). Returns (3,) in the same frame, m."""

    def __init__(self, start_p_AG, direction_AG, speed, max_distance=np.inf):
        direction = np.asarray(direction_AG, dtype=float)
        norm = np.linalg.norm(direction)
        if not norm > 0:
            raise ValueError("exploration_arm_path: direction_AG must be non-zero")
        if not speed >= 0:
            raise ValueError(f"exploration_arm_path: speed must be >= 0, got {speed}")
        self._start = np.asarray(start_p_AG, dtype=float).tolist()
        self._direction = direction.tolist()
        self._norm, self._speed, self._max_distance = float(norm), speed, max_distance

    def __call__(self, t):
        # Floats: numpy's start + distance * direction / norm, element by element.
        distance = min(self._speed * max(t, 0.0), self._max_distance)
        return np.array([s + distance * d / self._norm
                         for s, d in zip(self._start, self._direction)])


def exploration_arm_path(start_p_AG, direction_AG, speed, t, max_distance=np.inf):
    """ArmPath(start_p_AG, direction_AG, speed, max_distance) at t (s)."""
    return ArmPath(start_p_AG, direction_AG, speed, max_distance)(t)


class ExplorationArm(LeafSystem):
    """The arm's side of the exploration, updated every `period` s: hold FG at
    config.p_AG_FG_start until both fingers have touched, then slide it along
    SLIDE_DIRECTION_AG at config.arm_speed for config.explored_length.

    A discrete update, not a PeriodicStep: it runs after the ExplorationController's
    unrestricted update on the same tick, so it starts sliding on the tick the touch is
    reported.

    Args:
        config: the run's ExplorationExperimentConfig (p_AG_FG_start, arm_speed,
            explored_length are read).
    Input port:
        touched (1): the ExplorationController's touched flag.
    Output ports (from discrete state):
        p_AG_FG_desired (3): desired FG origin in AG (m), to the ArmInterface.
        slide_distance (1): distance slid so far (m).
    """

    def __init__(self, config, period=0.025):
        super().__init__()
        self._path = ArmPath(config.p_AG_FG_start, SLIDE_DIRECTION_AG, config.arm_speed,
                             config.explored_length)
        self._start = np.asarray(config.p_AG_FG_start, dtype=float)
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
        touch_time = context.get_discrete_state(self._touch_time_index).GetAtIndex(0)
        if touch_time == np.inf and self._touched_port.Eval(context)[0] > 0.5:
            touch_time = t
            discrete_state.get_mutable_vector(self._touch_time_index).SetAtIndex(0, t)
        p = self._path(t - touch_time)
        discrete_state.get_mutable_vector(self._position_index).SetFromVector(p)
        discrete_state.get_mutable_vector(self._distance_index).SetAtIndex(
            0, np.linalg.norm(p - self._start))
