"""The finger controller skips its idle ticks (periodic_step.py) and still makes every
tick's state bit-identical to stepping the pure `step` on every tick."""

import numpy as np
from pydrake.systems.analysis import Simulator

from tactile_drake.control.finger_controller import (
    FingerController, FingerControllerConfig, FingerControllerInputs, FingerMode, step)
from tactile_drake.control.handshake import ArmCommand
from tactile_drake.control.periodic_step import bit_identical
from tactile_drake.control.stiffness import STIFFNESS_CLASSES, UNCLASSIFIED

from step_counting import counting_steps

N = 9
THETA = np.concatenate([[0.0], np.full(8, 0.5)])
PHI = np.concatenate([[0.0], np.linspace(0, 2 * np.pi, 8, endpoint=False)])
GRASP_Q = np.array([[0.0, np.pi / 2, np.pi / 2]] * 2)
CONFIG = FingerControllerConfig()
HARD = STIFFNESS_CLASSES.index("hard")


CountingController = counting_steps(FingerController)


def _ports(tick):
    """Inputs at a tick: standby, a grasp from tick 4 with a new sample every 4 ticks
    (contact from tick 8, hard, held from tick 16), the hand moving all along."""
    sample = np.float64(tick // 4)  # scalars as the ports give them
    force = 0.0 if tick < 8 else min(0.2 * (tick - 6), 1.4)  # under the guard (1.5 N)
    forces = np.zeros((2, N, 3))
    forces[:, 0, 2] = force
    return dict(element_forces=forces, displacements=np.zeros((2, N, 2)), sample=sample,
                stiffness_class=HARD if tick >= 12 else UNCLASSIFIED,
                velocity_ratio=np.float64(1.25 if tick >= 12 else 0.0),
                arm_command=ArmCommand.START_GRASP if tick >= 4 else ArmCommand.NONE,
                R_AG_FG=np.eye(3), finger_joint_angles=GRASP_Q,
                p_AG_FG=np.array([0.2 + 1e-4 * tick, 0.25, -0.1]))


def test_idle_ticks_are_skipped_and_every_tick_matches_the_pure_step():
    system = CountingController(THETA, PHI, CONFIG)
    simulator = Simulator(system)
    context = simulator.get_mutable_context()
    reference = system.get_step_state(context)
    modes = []
    for tick in range(40):
        values = _ports(tick)
        _fix_ports(system, context, values)
        simulator.AdvanceTo((tick + 0.5) * CONFIG.period)  # the update at tick * period
        reference = step(reference, FingerControllerInputs(**values), CONFIG, THETA, PHI)
        assert bit_identical(system.get_step_state(context), reference), tick
        np.testing.assert_array_equal(
            system.GetOutputPort("fingertip_targets").Eval(context),
            reference.fingertip_x_FG)
        modes.append(system.get_step_state(context).mode)
    assert FingerMode.GRASP in modes and modes[-1] == FingerMode.HOLD
    # Skipped: standby ticks 2-3, and in HOLD the last two ticks of each sample though
    # the hand moves (only a rule that reads it would wake the step).
    assert system.steps <= 40 - 2 - 2 * 5


def _fix_ports(system, context, values):
    for k in (1, 2):
        system.GetInputPort(f"finger{k}_element_forces").FixValue(
            context, values["element_forces"][k - 1].ravel())
        system.GetInputPort(f"finger{k}_displacements").FixValue(
            context, values["displacements"][k - 1].ravel())
    for name, port in (("sample", "sensor_sample"), ("stiffness_class", None),
                       ("velocity_ratio", None), ("arm_command", None),
                       ("R_AG_FG", None), ("finger_joint_angles", None), ("p_AG_FG", None)):
        system.GetInputPort(port or name).FixValue(
            context, np.ravel(np.asarray(values[name], dtype=float)))


def _trace(system, simulators, schedules, ticks=40):
    """Each simulator's state and fingertip targets after each tick, the simulators
    advanced in turn one tick at a time, simulator i fed schedules[i](tick)."""
    traces = [[] for _ in simulators]
    for tick in range(ticks):
        for simulator, schedule, trace in zip(simulators, schedules, traces):
            context = simulator.get_mutable_context()
            _fix_ports(system, context, schedule(tick))
            simulator.AdvanceTo((tick + 0.5) * CONFIG.period)
            trace.append((system.get_step_state(context),
                          system.GetOutputPort("fingertip_targets").Eval(context).copy()))
    return traces


def test_simulators_of_one_system_stepped_in_turn_each_give_what_they_give_alone():
    # The fixed point and the latched outputs cached on the System are facts of the pure
    # step: another context stepped in between changes nothing.
    schedules = (_ports, lambda tick: _ports(tick + 3))  # the other's samples fall later
    alone = []
    for schedule in schedules:
        system = FingerController(THETA, PHI, CONFIG)
        alone += _trace(system, [Simulator(system)], [schedule])
    system = FingerController(THETA, PHI, CONFIG)
    in_turn = _trace(system, [Simulator(system) for _ in schedules], schedules)
    for reference, trace in zip(alone, in_turn):
        for (state, targets), (expected, expected_targets) in zip(trace, reference):
            assert bit_identical(state, expected)
            assert targets.tobytes() == expected_targets.tobytes()
    assert not bit_identical(in_turn[0][-6][0], in_turn[1][-6][0])  # they differ
