"""The benchmark's callback wrappers: timed and idle callbacks of our LeafSystems."""

import numpy as np
from pydrake.systems.analysis import Simulator

from tactile_drake.control.arm_interface import NUM_JOINTS, ArmInterface
from tactile_drake.control.arm_trajectory import ArmTrajectory, ArmTrajectoryConfig
from tactile_drake.control.handshake import FingerStatus
from tactile_drake.control.periodic_step import PeriodicStep
from benchmarking.profiling import idle_callbacks, timed_callbacks

CONFIG = ArmTrajectoryConfig()


def _arm_after_one_tick(system):
    """The trajectory's commanded position after its update at t = 0."""
    simulator = Simulator(system)
    context = simulator.get_mutable_context()
    system.GetInputPort("finger_status").FixValue(context, [FingerStatus.STANDBY])
    system.GetInputPort("grasp_offset_AG").FixValue(context, np.zeros(3))
    simulator.AdvanceTo(CONFIG.period / 2)
    return system.GetOutputPort("p_AG_FG_desired").Eval(context).copy()


def test_timed_callbacks_time_each_system_and_restore_the_classes():
    update = PeriodicStep._update
    with timed_callbacks() as totals:
        system = ArmTrajectory(CONFIG)
    assert PeriodicStep._update is update
    moved = _arm_after_one_tick(system)
    assert list(totals) == ["ArmTrajectory._update"] and totals["ArmTrajectory._update"] > 0
    assert not np.array_equal(moved, CONFIG.p_AG_initial)  # the timed update still ran


def test_idle_callbacks_leave_state_and_outputs_but_run_what_is_kept():
    update = PeriodicStep._update
    with idle_callbacks({}):
        idle = ArmTrajectory(CONFIG)
    assert PeriodicStep._update is update
    np.testing.assert_array_equal(_arm_after_one_tick(idle), CONFIG.p_AG_initial)

    written = np.arange(2.0 * NUM_JOINTS)
    with idle_callbacks({(ArmInterface, "_update"): lambda self, context, state:
                         state.get_mutable_vector(0).SetFromVector(written)}):
        interface = ArmInterface(CONFIG.p_AG_initial, (0.03, 0.03))
    simulator = Simulator(interface)
    context = simulator.get_mutable_context()
    for name, size in (("p_AG_FG_desired", 3), ("fingertip_targets", 2),
                       ("arm_state", 2 * NUM_JOINTS)):
        interface.GetInputPort(name).FixValue(context, np.zeros(size))
    simulator.AdvanceTo(0.01)
    np.testing.assert_array_equal(interface.GetOutputPort("desired_state").Eval(context),
                                  written)
