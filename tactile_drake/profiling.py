"""Where wall time goes: wrap the callbacks of our own LeafSystems with timers (for the
benchmark only; the wrapping must happen before the systems are constructed, because
Drake keeps the bound methods it was given)."""

import contextlib
import importlib
import functools
import time

from pydrake.systems.framework import LeafSystem


SYSTEM_MODULES = ("contact_summary", "control.arm_interface", "control.arm_trajectory",
                  "control.exploration", "control.exploration_arm",
                  "control.finger_controller", "control.periodic_step", "control.stiffness",
                  "sensor.system", "truth_probe")


def _our_leaf_systems():
    for name in SYSTEM_MODULES:
        importlib.import_module(f"tactile_drake.{name}")

    def walk(cls):
        for sub in cls.__subclasses__():
            yield sub
            yield from walk(sub)
    return [c for c in walk(LeafSystem) if c.__module__.startswith("tactile_drake")]


@contextlib.contextmanager
def timed_callbacks():
    """Yield a dict {'Class.method': seconds} filled while systems built inside the
    block run; restores the classes afterwards. Class is the system's own class, also
    for a method it inherits (the PeriodicStep controllers share one `_update`)."""
    totals = {}
    patched = []
    for cls in _our_leaf_systems():
        for name, member in list(vars(cls).items()):
            if callable(member) and (name.startswith("Calc") or name == "_update"):
                def wrapper(self, *args, _f=member, _name=name, **kwargs):
                    start = time.perf_counter()
                    try:
                        return _f(self, *args, **kwargs)
                    finally:
                        key = f"{type(self).__name__}.{_name}"
                        totals[key] = totals.get(key, 0.0) + time.perf_counter() - start

                setattr(cls, name, functools.wraps(member)(wrapper))
                patched.append((cls, name, member))
    try:
        yield totals
    finally:
        for cls, name, member in patched:
            setattr(cls, name, member)
