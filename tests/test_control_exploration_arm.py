"""The exploration's arm (seed 002): the sliding path and the LeafSystem that starts it
on touch."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from tactile_drake.control.exploration_arm import (SLIDE_DIRECTION_AG, ExplorationArm,
                                                   exploration_arm_path)
from tactile_drake.experiments.exploration_config import ExplorationExperimentConfig

DT = 0.025  # s, the arm update period


def test_exploration_arm_path():
    p = exploration_arm_path([0.2, 0.25, -0.1], [0.0, 0.0, -2.0], 0.0005, 10.0)
    np.testing.assert_allclose(p, [0.2, 0.25, -0.105])
    np.testing.assert_allclose(
        exploration_arm_path([0.2, 0.25, -0.1], [0.0, 0.0, 1.0], 0.0005, -1.0),
        [0.2, 0.25, -0.1])
    np.testing.assert_allclose(
        exploration_arm_path([0.2, 0.25, -0.1], [0.0, 0.0, -1.0], 0.0005, 10.0, 0.002),
        [0.2, 0.25, -0.102])
    with pytest.raises(ValueError, match="direction_AG"):
        exploration_arm_path([0, 0, 0], [0, 0, 0], 0.0005, 1.0)


def test_exploration_arm_holds_until_touched_then_slides_its_length():
    config = ExplorationExperimentConfig(explored_length=0.001)
    system = ExplorationArm(config, DT)
    assert system.num_input_ports() == 1 and system.GetInputPort("touched").size() == 1
    assert system.GetOutputPort("p_AG_FG_desired").size() == 3
    assert system.GetOutputPort("slide_distance").size() == 1
    simulator = Simulator(system)
    context = simulator.get_mutable_context()
    touched = system.GetInputPort("touched")
    p = system.GetOutputPort("p_AG_FG_desired")
    distance = system.GetOutputPort("slide_distance")
    touched.FixValue(context, [0.0])
    simulator.AdvanceTo(1.0)
    np.testing.assert_array_equal(p.Eval(context), config.p_AG_FG_start)
    touched.FixValue(context, [1.0])  # first seen by the update at t = 1 s
    simulator.AdvanceTo(1.0 + 40.5 * DT)
    expected = 40 * DT * config.arm_speed
    assert distance.Eval(context)[0] == pytest.approx(expected)
    np.testing.assert_allclose(
        p.Eval(context), np.asarray(config.p_AG_FG_start)
        + expected * np.asarray(SLIDE_DIRECTION_AG), atol=1e-15)
    touched.FixValue(context, [0.0])  # the touch is latched
    simulator.AdvanceTo(10.0)
    assert distance.Eval(context)[0] == pytest.approx(config.explored_length)
