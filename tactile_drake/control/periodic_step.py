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
            return ArmTrajectoryState(*arm_step(*state[:2], status, self._config))

The update is an unrestricted event: a discrete update cannot change an abstract state,
and the Simulator applies unrestricted updates before discrete ones at the same time, so
the discrete systems updating on a controller tick (the IK interface, the exploration
arm, the plant) read its new outputs.

The outputs are latched: each extractor runs once per step, on the new state, into a
discrete-state vector that a state output port exposes (rewritten only when its bytes
change: most steps change one output of several). Reading them then runs no Python
however often they are read (by the IK interface, the other controllers, the loggers; a
port feeding the plant is evaluated at each plant step). Set a state only through
`set_step_state`, which keeps the latched outputs in step with it.

The state is shared, never copied: pydrake deep-copies an abstract value each time Drake
copies a state (twice per unrestricted update: into the update's scratch state and
back), which can cost as much as a small controller's whole step. A step must therefore
return new arrays and never modify those of the state it was given.

Idle ticks cost almost nothing: a step that reads its inputs only through
`recorded_inputs` (named inputs, each read from its ports when the step first uses it)
and returns a state bit-identical to the one it was given has shown a fixed point
`step(S, inputs it read) = S`. The step being pure, while the state is still S and the
ports it read hold the same values, it would take the same path to the same S again: the
tick then only compares those ports (no step, no latching). Facts of a pure function,
they hold in any context; the step must read nothing else from the context (nor its
config change). The finger controller skips this way in STANDBY and HOLD between sensor
samples, the exploration controller while both fingers hold, the stiffness classifier
but for the two samples that classify; a step that gains little (the arm trajectory:
25 % of its ticks idle) is cheaper reading its ports directly. A step woken by an input
(a new sensor sample, say) shows its next fixed point, if any, on the tick after.

The caches kept on the System (that fixed point, the outputs latched last) are facts of
the pure step and extractors, so one System serves any number of contexts: Simulators
of one diagram advanced in turn each give exactly what they give alone.
"""

import dataclasses as dc
import operator
import struct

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


class RecordedInputs:
    """A step's inputs by attribute name, each read from the context at its first use
    (`readers`: name -> (input ports, convert(*port values) -> the input)); `reads`
    holds every port value read so far (their bytes are taken only when the step
    shows a fixed point)."""

    def __init__(self, context, readers):
        self._context = context
        self._readers = readers
        self.reads = {}

    def __getattr__(self, name):
        try:
            ports, convert = self._readers[name]
        except KeyError:
            raise AttributeError(f"no step input '{name}'") from None
        values = []
        for port in ports:
            value = port.Eval(self._context)
            self.reads[port] = value
            values.append(value)
        value = convert(*values)
        setattr(self, name, value)  # later uses find it without coming back here
        return value


def bit_identical(a, b):
    """Whether two step states (dataclasses or tuples of arrays, floats, ints, enums,
    None) are the same bit for bit (-0.0 is not 0.0; NaN is NaN)."""
    if a is b:
        return True
    cls = type(a)
    if cls is not type(b):
        return False
    kind = _KINDS.get(cls)
    if kind is None:
        kind = _KINDS[cls] = _kind(cls)
    if kind is _ARRAY:
        return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
    if kind is _FLOAT:
        return _pack_double(a) == _pack_double(b)
    if kind is _TUPLE:
        return len(a) == len(b) and all(map(bit_identical, a, b))
    if kind is _EQUAL:
        return a == b
    if kind is _OTHER:
        return False
    return all(map(bit_identical, kind(a), kind(b)))  # a dataclass: kind reads its fields


_ARRAY, _FLOAT, _TUPLE, _EQUAL, _OTHER = (object() for _ in range(5))
_KINDS = {}  # type -> how bit_identical compares its values (a dataclass: its fields' getter)
_pack_double = struct.Struct("<d").pack


def _kind(cls):
    if issubclass(cls, np.ndarray):
        return _ARRAY
    if issubclass(cls, float):
        return _FLOAT
    if dc.is_dataclass(cls):
        names = [f.name for f in dc.fields(cls)]
        if len(names) > 1:
            return operator.attrgetter(*names)  # all of them at once, as a tuple
        return lambda value: tuple(getattr(value, name) for name in names)
    if issubclass(cls, tuple):
        return _TUPLE
    if issubclass(cls, (int, str)):  # bool and IntEnum too
        return _EQUAL
    return _OTHER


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
        self._inputs = None  # the RecordedInputs of the step running now
        self._fixed_point = None  # (S, ((port, bytes), ...)): step(S, those) = S
        # (S, the bytes of each output latched from S, their values), for the S latched
        # last: facts of the pure extractors, so in any context a step from S rewrites
        # only the outputs it changes.
        self._latched = self._latch(initial_state)

    def next_state(self, context, state):
        """The state after one step from `state`, reading the inputs from `context`."""
        raise NotImplementedError(f"{type(self).__name__} must implement next_state")

    def recorded_inputs(self, context, readers):
        """The step's inputs, read lazily and recorded (see RecordedInputs): a step that
        reads its inputs only through this is skipped while idle (module docstring)."""
        self._inputs = RecordedInputs(context, readers)
        return self._inputs

    def get_step_state(self, context):
        """The current state value."""
        return context.get_abstract_state(self._state_index).get_value().value

    def set_step_state(self, context, state):
        """Replace the state, and the outputs latched from it."""
        context.SetAbstractState(self._state_index, _Shared(state))
        self._latched = self._latch(state)
        for (index, _), value in zip(self._outputs, self._latched[2]):
            context.SetDiscreteState(index, np.asarray(value, dtype=float).reshape(-1))

    def _step(self, context, state):
        """(next_state(context, state), its RecordedInputs or None)."""
        self._inputs = None
        new = self.next_state(context, state)
        inputs, self._inputs = self._inputs, None
        return new, inputs

    @staticmethod
    def _extracted(extract, state):
        return np.asarray(extract(state), dtype=float).reshape(-1)

    def _latch(self, state):
        """(state, the bytes of each output latched from it, each output's value)."""
        values = [extract(state) for _, extract in self._outputs]
        return state, [_output_bytes(value) for value in values], values

    def _update(self, context, state):
        current = self.get_step_state(context)
        fixed = self._fixed_point
        if fixed is not None and fixed[0] is current and _still_reads(context, fixed[1]):
            return  # the step would give `current` again: `state` holds it already
        new, inputs = self._step(context, current)
        if inputs is not None and bit_identical(new, current):
            self._fixed_point = (current, _recorded(inputs))
            return
        state.get_mutable_abstract_state(self._state_index).set_value(_Shared(new))
        latched = self._latch(new)
        held = self._latched[1] if self._latched[0] is current else [None] * len(latched[1])
        for (index, _), value, key, held_key in zip(self._outputs, latched[2], latched[1],
                                                     held):
            if key != held_key:  # else `state` holds it already
                state.get_mutable_discrete_state(index).SetFromVector(value)
        self._latched = latched


def _output_bytes(value):
    """The bytes of an output value (a sequence of floats) as the float64 vector it is
    latched as; a list (most outputs: [float(s.phase)]) is packed without numpy."""
    if type(value) is list:
        pack = _PACKS.get(len(value))
        if pack is None:
            pack = _PACKS[len(value)] = struct.Struct(f"={len(value)}d").pack
        return pack(*value)
    return np.asarray(value, dtype=float).tobytes()


_PACKS = {}  # length -> struct pack of that many native float64s


def _recorded(inputs):
    """((port, bytes), ...) of the port values a step read through `inputs`."""
    return tuple((port, value.tobytes()) for port, value in inputs.reads.items())


def _still_reads(context, reads):
    """Whether each port holds the bytes recorded for it."""
    for port, value in reads:
        if port.Eval(context).tobytes() != value:
            return False
    return True
