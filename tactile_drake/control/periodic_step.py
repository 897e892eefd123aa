"""A pure step run every period, as a LeafSystem: the controllers' common wrapper.

A controller is a pure function `state -> next state` of its inputs and config; its
state is one immutable value (a frozen dataclass or NamedTuple) kept whole as the
system's abstract state, so adding a field is one edit. A subclass declares its input
ports, calls `PeriodicStep.__init__` with the period, the initial state and one output
extractor per output port, and implements `next_state(context, state)`: read the inputs,
call the pure step.

    class ArmTrajectory(PeriodicStep):
        def __init__(self, config):
            self._config = config
            super().__init__(config.period, ArmTrajectoryState(ArmPhase.MOVE1, p0),
                             outputs={"p_AG_FG_desired": lambda s: s.p_AG_FG,
                                      "phase": lambda s: [float(s.phase)]})
            self._status_port = self.DeclareVectorInputPort("finger_status", 1)

        def next_state(self, context, state):
            status = FingerStatus.from_port_value(self._status_port.Eval(context)[0])
            return ArmTrajectoryState(*arm_step(*state, status, self._config))

The update is an unrestricted event: a discrete update cannot change an abstract state,
and the Simulator applies unrestricted updates before discrete ones at the same time, so
the discrete systems updating on a controller tick (the IK interface, the exploration
arm, the plant) read its new outputs.

The outputs are latched: each extractor runs once per step, on the new state, into a
discrete-state vector that a state output port exposes. Reading them then runs no Python
however often they are read (by the IK interface, the other controllers, the loggers; a
port feeding the plant is evaluated at each plant step). Set a state only through
`set_step_state`, which keeps the latched outputs in step with it.

The state is shared, never copied: pydrake deep-copies an abstract value each time Drake
copies a state (twice per unrestricted update: into the update's scratch state and
back); that measured 10 us per tick for the arm trajectory's state, 25 us for the finger
controller's, as much as the arm's whole step. A step must therefore return new arrays
and never modify those of the state it was given.
"""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem


class _Shared:
    """An immutable state, held so that deep copies of it share it."""
    __slots__ = ("value",)

    def __init__(self, value):
        self.value = value

    def __deepcopy__(self, memo):
        return self


class PeriodicStep(LeafSystem):
    """Runs `next_state` every `period` s from t = 0 (see the module docstring).

    Args:
        period: s, > 0.
        initial_state: the state before the first step (immutable: steps return a new
            one, with new arrays).
        outputs: {port name: extract}, extract(state) -> the port's value, a sequence of
            floats (its size is taken from the initial state's).
    """

    def __init__(self, period, initial_state, outputs):
        super().__init__()
        if not period > 0:
            raise ValueError(f"{type(self).__name__}: period must be > 0 s, got {period}")
        self._state_index = self.DeclareAbstractState(
            AbstractValue.Make(_Shared(initial_state)))
        self._outputs = []
        for name, extract in outputs.items():
            index = self.DeclareDiscreteState(self._extracted(extract, initial_state))
            self.DeclareStateOutputPort(name, index)
            self._outputs.append((index, extract))
        self.DeclarePeriodicUnrestrictedUpdateEvent(period_sec=period, offset_sec=0.0,
                                                    update=self._update)

    def next_state(self, context, state):
        """The state after one step from `state`, reading the inputs from `context`."""
        raise NotImplementedError(f"{type(self).__name__} must implement next_state")

    def get_step_state(self, context):
        """The current state value."""
        return context.get_abstract_state(self._state_index).get_value().value

    def set_step_state(self, context, state):
        """Replace the state, and the outputs latched from it."""
        context.SetAbstractState(self._state_index, _Shared(state))
        for index, extract in self._outputs:
            context.SetDiscreteState(index, self._extracted(extract, state))

    @staticmethod
    def _extracted(extract, state):
        return np.asarray(extract(state), dtype=float).reshape(-1)

    def _update(self, context, state):
        new = self.next_state(context, self.get_step_state(context))
        state.get_mutable_abstract_state(self._state_index).set_value(_Shared(new))
        for index, extract in self._outputs:
            state.get_mutable_discrete_state(index).SetFromVector(extract(new))
