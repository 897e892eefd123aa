"""The PeriodicStep adapter alone: a counter whose state is a NamedTuple, its latched
outputs, setting its state, and the order against a discrete system on the same tick."""

from typing import NamedTuple

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem

from tactile_drake.control.periodic_step import PeriodicStep

PERIOD = 0.1


class CounterState(NamedTuple):
    count: int
    total: float


class Counter(PeriodicStep):
    """Counts its steps and sums its input `increment`."""

    def __init__(self):
        super().__init__(PERIOD, CounterState(0, 0.0), outputs={
            "count": lambda s: [float(s.count)],
            "summary": lambda s: [s.total, s.total / max(s.count, 1)]})
        self._increment = self.DeclareVectorInputPort("increment", 1)

    def next_state(self, context, state):
        return CounterState(state.count + 1, state.total + self._increment.Eval(context)[0])


class Follower(LeafSystem):
    """Copies its input at each discrete update, with the Counter's period."""

    def __init__(self):
        super().__init__()
        self._input = self.DeclareVectorInputPort("u", 1)
        index = self.DeclareDiscreteState(1)
        self.DeclareStateOutputPort("y", index)
        self.DeclarePeriodicDiscreteUpdateEvent(
            PERIOD, 0.0, lambda context, state: state.get_mutable_vector(0).SetFromVector(
                self._input.Eval(context)))


def test_outputs_are_latched_from_the_initial_state_and_each_step():
    system = Counter()
    assert system.GetOutputPort("count").size() == 1
    assert system.GetOutputPort("summary").size() == 2
    simulator = Simulator(system)
    context = simulator.get_mutable_context()
    assert system.GetOutputPort("count").Eval(context)[0] == 0.0
    system.GetInputPort("increment").FixValue(context, [2.0])
    simulator.AdvanceTo(2.5 * PERIOD)  # steps at t = 0, PERIOD, 2 PERIOD
    assert system.get_step_state(context) == CounterState(3, 6.0)
    assert system.GetOutputPort("count").Eval(context)[0] == 3.0
    np.testing.assert_array_equal(system.GetOutputPort("summary").Eval(context), [6.0, 2.0])


def test_set_step_state_sets_the_outputs_too():
    system = Counter()
    context = system.CreateDefaultContext()
    system.set_step_state(context, CounterState(4, 10.0))
    assert system.get_step_state(context) == CounterState(4, 10.0)
    np.testing.assert_array_equal(system.GetOutputPort("summary").Eval(context), [10.0, 2.5])


def test_a_discrete_system_on_the_same_tick_reads_the_new_output():
    builder = DiagramBuilder()
    counter = builder.AddSystem(Counter())
    follower = builder.AddSystem(Follower())
    builder.Connect(counter.GetOutputPort("count"), follower.GetInputPort("u"))
    builder.ExportInput(counter.GetInputPort("increment"))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    diagram.get_input_port(0).FixValue(context, [0.0])
    simulator.AdvanceTo(0.5 * PERIOD)  # the tick at t = 0: count 0 -> 1
    assert follower.GetOutputPort("y").Eval(follower.GetMyContextFromRoot(context))[0] == 1.0


def test_a_bad_period_and_a_missing_step_are_named():
    class NoStep(PeriodicStep):
        pass

    with pytest.raises(ValueError, match="NoStep: period must be > 0"):
        NoStep(0.0, CounterState(0, 0.0), outputs={})
    system = NoStep(PERIOD, CounterState(0, 0.0), outputs={})
    with pytest.raises(NotImplementedError, match="NoStep must implement next_state"):
        Simulator(system).AdvanceTo(0.0)


def test_copies_of_the_context_share_the_state_instead_of_deep_copying_it():
    system = Counter()
    context = system.CreateDefaultContext()
    system.set_step_state(context, CounterState(1, 2.0))
    assert system.get_step_state(context.Clone()) is system.get_step_state(context)
