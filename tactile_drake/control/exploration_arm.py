"""The arm's side of the exploration of seed 002: hold the hand still until both fingers
have touched the object, then slide it along the object at constant speed."""

import numpy as np
from pydrake.systems.framework import LeafSystem

# The arm slides the hand along -z_AG: the fingers close along x_FG = y_AG in the grasp
# posture (kinematics.R_AG_FG_GRASP), so the object's width lies along y_AG and its
# length along z_AG.
SLIDE_DIRECTION_AG = (0.0, 0.0, -1.0)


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
