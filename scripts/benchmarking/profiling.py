"""Where wall time goes: wrap the callbacks of our own LeafSystems with timers (for the
benchmark only; the wrapping must happen before the systems are constructed, because
Drake keeps the bound methods it was given)."""

import contextlib
import importlib
import functools
import time

from pydrake.systems.framework import LeafSystem


SYSTEM_MODULES = ("station.contact_summary", "control.arm_interface", "control.arm_trajectory",
                  "control.exploration", "control.exploration_arm",
                  "control.finger_controller", "control.periodic_step", "control.stiffness",
                  "sensor.system", "station.truth_probe")


def _our_leaf_systems():
    for name in SYSTEM_MODULES:
        importlib.import_module(f"tactile_drake.{name}")

    def walk(cls):
        for sub in cls.__subclasses__():
            yield sub
            yield from walk(sub)
    return [c for c in walk(LeafSystem) if c.__module__.startswith("tactile_drake")]


def _callbacks():
    """(class, name, function) of each of our systems' callbacks: its `_update` and
    output `Calc*` methods."""
    for cls in _our_leaf_systems():
        for name, member in list(vars(cls).items()):
            if callable(member) and (name.startswith("Calc") or name == "_update"):
                yield cls, name, member


@contextlib.contextmanager
def _replaced(replacement):
    """Each callback replaced by replacement(class, name, function) inside the block."""
    patched = []
    for cls, name, member in _callbacks():
        setattr(cls, name, functools.wraps(member)(replacement(cls, name, member)))
        patched.append((cls, name, member))
    try:
        yield
    finally:
        for cls, name, member in patched:
            setattr(cls, name, member)


@contextlib.contextmanager
def timed_callbacks():
    """Yield a dict {'Class.method': seconds} filled while systems built inside the
    block run; restores the classes afterwards. Class is the system's own class, also
    for a method it inherits (the PeriodicStep controllers share one `_update`)."""
    totals = {}

    def timed(cls, name, member):
        def wrapper(self, *args, **kwargs):
            start = time.perf_counter()
            try:
                return member(self, *args, **kwargs)
            finally:
                key = f"{type(self).__name__}.{name}"
                totals[key] = totals.get(key, 0.0) + time.perf_counter() - start
        return wrapper

    with _replaced(timed):
        yield totals


@contextlib.contextmanager
def idle_callbacks(keep):
    """Systems built inside the block run none of our callbacks but those in `keep`
    ({(class, method name): function(self, *args)}, run instead of the method): the
    others return at once, leaving states and outputs as they are. What the diagram
    costs then is Drake's part of our systems (their events, state copies, ports, the
    loggers and each call into Python), the floor under our Python's own cost."""
    def idle(cls, name, member):
        function = keep.get((cls, name))
        if function is not None:
            return function

        def nothing(self, *args, **kwargs):
            return None
        return nothing

    with _replaced(idle):
        yield
