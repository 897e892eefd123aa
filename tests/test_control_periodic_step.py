"""The PeriodicStep adapter alone: a counter whose state is a NamedTuple, its latched
outputs, setting its state, the order against a discrete system on the same tick, and
the skipping of idle steps (recorded inputs, bit-identical fixed points)."""

import dataclasses as dc
from typing import NamedTuple

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem

from tactile_drake.control.periodic_step import PeriodicStep, bit_identical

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


class Latch(PeriodicStep):
    """Holds its input `u` while `gate` > 0.5 (reading `u` only then); counts its steps."""

    def __init__(self, record=True):
        super().__init__(PERIOD, 0.0, outputs={"y": lambda s: [s]})
        self.steps = 0
        self._record = record
        self._readers = {"gate": ((self.DeclareVectorInputPort("gate", 1),), lambda v: v[0]),
                         "u": ((self.DeclareVectorInputPort("u", 1),), lambda v: float(v[0]))}

    def next_state(self, context, state):
        self.steps += 1
        inputs = (self.recorded_inputs(context, self._readers) if self._record else
                  type("Eager", (), {k: convert(*(p.Eval(context) for p in ports))
                                     for k, (ports, convert) in self._readers.items()}))
        return inputs.u if inputs.gate > 0.5 else state


def _latch(record=True):
    system = Latch(record)
    simulator = Simulator(system)
    context = simulator.get_mutable_context()
    system.GetInputPort("gate").FixValue(context, [1.0])
    system.GetInputPort("u").FixValue(context, [2.0])
    return system, simulator, context


def test_an_idle_step_is_skipped_until_an_input_it_read_changes():
    system, simulator, context = _latch()
    simulator.AdvanceTo(4.5 * PERIOD)  # 5 ticks: 0 -> 2, then 2 -> 2 shows the fixed point
    assert system.steps == 2 and system.get_step_state(context) == 2.0
    system.GetInputPort("u").FixValue(context, [3.0])
    simulator.AdvanceTo(6.5 * PERIOD)
    assert system.steps == 4 and system.GetOutputPort("y").Eval(context)[0] == 3.0
    # Gate closed: `u` is not read, so its changes do not wake the step.
    system.GetInputPort("gate").FixValue(context, [0.0])
    simulator.AdvanceTo(7.5 * PERIOD)
    steps = system.steps
    system.GetInputPort("u").FixValue(context, [5.0])
    simulator.AdvanceTo(9.5 * PERIOD)
    assert system.steps == steps and system.get_step_state(context) == 3.0
    system.set_step_state(context, 1.0)  # a new state: stepped again
    simulator.AdvanceTo(10.5 * PERIOD)
    assert system.steps == steps + 1


def test_a_woken_idle_step_shows_its_next_fixed_point_on_the_tick_after():
    system, simulator, context = _latch()
    simulator.AdvanceTo(4.5 * PERIOD)  # idle from the tick at PERIOD on
    system.GetInputPort("u").FixValue(context, [3.0])
    simulator.AdvanceTo(5.5 * PERIOD)  # woken at 5 PERIOD: 2 -> 3
    assert system.steps == 3 and system.get_step_state(context) == 3.0
    simulator.AdvanceTo(9.5 * PERIOD)  # 3 -> 3 at 6 PERIOD
    assert system.steps == 4  # the ticks after it are skipped


class Approach(PeriodicStep):
    """Moves its state toward its input `u` by at most 1 per step."""

    def __init__(self):
        super().__init__(PERIOD, 0.0, outputs={"y": lambda s: [s]})
        self._readers = {"u": ((self.DeclareVectorInputPort("u", 1),),
                               lambda v: float(v[0]))}

    def next_state(self, context, state):
        u = self.recorded_inputs(context, self._readers).u
        return state + max(-1.0, min(1.0, u - state))


def test_a_woken_step_that_goes_on_moving_steps_on_every_tick():
    system = Approach()
    simulator = Simulator(system)
    context = simulator.get_mutable_context()
    system.GetInputPort("u").FixValue(context, [0.0])
    simulator.AdvanceTo(2.5 * PERIOD)  # idle at 0
    system.GetInputPort("u").FixValue(context, [3.0])
    for tick, expected in ((3, 1.0), (4, 2.0), (5, 3.0), (6, 3.0)):
        simulator.AdvanceTo((tick + 0.5) * PERIOD)
        assert system.GetOutputPort("y").Eval(context)[0] == expected


def test_a_step_reading_its_ports_directly_is_never_skipped():
    system, simulator, _ = _latch(record=False)
    simulator.AdvanceTo(4.5 * PERIOD)
    assert system.steps == 5


def test_recorded_inputs_name_an_unknown_input():
    system = Latch()
    inputs = system.recorded_inputs(system.CreateDefaultContext(), system._readers)
    with pytest.raises(AttributeError, match="no step input 'v'"):
        inputs.v


@dc.dataclass(frozen=True)
class _Pair:
    a: np.ndarray
    b: float


@dc.dataclass(frozen=True)
class _One:
    a: float


@pytest.mark.parametrize("x, y, same", [
    (0.0, 0.0, True), (0.0, -0.0, False), (np.nan, np.nan, True), (1, 1.0, False),
    (np.zeros(2), np.zeros(2), True), (np.zeros(2), np.zeros(3), False),
    (np.zeros(2), np.zeros(2, dtype=np.float32), False),
    (_Pair(np.ones(2), 1.0), _Pair(np.ones(2), 1.0), True),
    (_Pair(np.ones(2), 1.0), _Pair(np.array([1.0, -0.0]), 1.0), False),
    (CounterState(1, 2.0), CounterState(1, 2.0), True),
    (CounterState(1, 2.0), CounterState(2, 2.0), False), (None, None, True),
    (object(), object(), False), (_One(1.0), _One(1.0), True), (_One(1.0), _One(-0.0), False)])
def test_bit_identical(x, y, same):
    assert bit_identical(x, y) is same


def test_outputs_stay_latched_with_contexts_stepped_in_turn():
    # Each step rewrites only the outputs that changed; whether the others hold the
    # right values depends on which state the context held, not on the last one stepped.
    system = Counter()
    simulators = [Simulator(system) for _ in range(2)]
    for increment, simulator in zip((1.0, 0.0), simulators):
        system.GetInputPort("increment").FixValue(simulator.get_mutable_context(),
                                                  [increment])
    system.set_step_state(simulators[1].get_mutable_context(), CounterState(5, 10.0))
    for k in range(1, 4):
        for simulator in simulators:
            simulator.AdvanceTo((k - 0.5) * PERIOD)
    for simulator, count, total in zip(simulators, (3, 8), (3.0, 10.0)):
        context = simulator.get_context()
        assert system.get_step_state(context) == CounterState(count, total)
        assert system.GetOutputPort("count").Eval(context)[0] == count
        np.testing.assert_array_equal(system.GetOutputPort("summary").Eval(context),
                                      [total, total / count])


def test_a_step_rewrites_the_outputs_it_changes_from_what_its_context_held():
    # Not from what the last step latched, in another context.
    system, simulator, context = _latch()
    other = Simulator(system)
    other_context = other.get_mutable_context()
    system.GetInputPort("gate").FixValue(other_context, [1.0])
    system.GetInputPort("u").FixValue(other_context, [2.0])
    system.set_step_state(other_context, 1.0)
    simulator.AdvanceTo(0.5 * PERIOD)  # 0 -> 2, latched last
    other.AdvanceTo(0.5 * PERIOD)  # 1 -> 2
    assert system.GetOutputPort("y").Eval(other_context)[0] == 2.0
    assert system.GetOutputPort("y").Eval(context)[0] == 2.0
