"""Logged signals are stamped with the time their value was computed (runner.py): a
counting system's count stamped t is the number of its updates at or before t, at the
sensor's 100 ms and the controllers' 25 ms; an output current at the instant is stamped
when published; and the sensor's own reading of the plant's contact force lines up with
the plant's at the same stamps."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem

from tactile_drake.control.periodic_step import PeriodicStep
from tactile_drake.experiments import squeeze_demo
from tactile_drake.experiments.runner import (collect_signals, log_as_read, log_computed,
                                              simulate_diagram)
from tactile_drake.station.contact_summary import SUMMARY_SIZE

END_S = 1.0


class DiscreteCounter(LeafSystem):
    """Counts its periodic discrete updates (as the IK interface and the exploration arm
    update)."""

    def __init__(self, period):
        super().__init__()
        index = self.DeclareDiscreteState(1)
        self.DeclareStateOutputPort("count", index)
        self.DeclarePeriodicDiscreteUpdateEvent(period_sec=period, offset_sec=0.0,
                                                update=self._count)

    def _count(self, context, discrete_state):
        discrete_state.set_value(context.get_discrete_state_vector().get_value() + 1)


class StepCounter(PeriodicStep):
    """Counts its steps through PeriodicStep (the controllers' unrestricted update)."""

    def __init__(self, period):
        super().__init__(period, 0, outputs={"count": lambda n: [float(n)]})

    def next_state(self, context, state):
        return state + 1


class Clock(LeafSystem):
    """The time now, computed when read."""

    def __init__(self):
        super().__init__()
        self.DeclareVectorOutputPort("t", 1, self._now)

    def _now(self, context, output: BasicVector):
        output.SetAtIndex(0, context.get_time())


@pytest.mark.parametrize("period", [0.1, 0.025])
def test_a_count_is_stamped_with_the_update_that_computed_it(period):
    builder = DiagramBuilder()
    logs = {}
    for name, counter in (("discrete", DiscreteCounter(period)),
                          ("step", StepCounter(period))):
        system = builder.AddSystem(counter)
        logs[name] = log_computed(builder, system.GetOutputPort("count"), period)
    logs["clock"] = log_as_read(builder, builder.AddSystem(Clock()).get_output_port(),
                                period)
    simulator = Simulator(builder.Build())
    simulator.AdvanceTo(END_S)
    signals = collect_signals(logs, simulator.get_context())

    n = round(END_S / period)
    for name in ("discrete", "step"):
        t, count = signals[name + ".t"], signals[name][:, 0]
        # The updates at 0, period, ..., END_S - period; the one at END_S is not run.
        np.testing.assert_array_equal(t, np.arange(n) * period)
        np.testing.assert_array_equal(count, np.arange(1, n + 1))
    np.testing.assert_array_equal(signals["clock.t"], np.arange(n + 1) * period)
    np.testing.assert_array_equal(signals["clock"][:, 0], signals["clock.t"])


def test_without_the_restamping_a_count_is_one_period_late():
    # What the re-stamping corrects: the logger at t publishes before the update at t.
    period = 0.1
    builder = DiagramBuilder()
    counter = builder.AddSystem(DiscreteCounter(period))
    log = log_computed(builder, counter.GetOutputPort("count"), period)
    simulator = Simulator(builder.Build())
    simulator.AdvanceTo(END_S)
    raw = log.sink.FindLog(simulator.get_context())
    np.testing.assert_array_equal(raw.data()[0], np.round(raw.sample_times() / period))


def test_the_sensor_reads_the_plant_force_of_its_own_stamp():
    # The squeeze's force changes from sample to sample: a sensor sample stamped one
    # period late would not match the plant's force at its stamp.
    scenario = squeeze_demo.default_scenario()
    scenario.duration_s = 4.0
    diagram, station, logs, traj = squeeze_demo.build_squeeze_demo(
        scenario, log_period=scenario.sensor.period, with_sensors=True)
    q0 = traj.value(0.0)[:, 0]
    simulator, _ = simulate_diagram(diagram, scenario, lambda context: (
        squeeze_demo.set_initial_arm_state(diagram, station, context, q0)), progress=False)
    signals = collect_signals(logs, simulator.get_context())

    t_plant = signals["contact.t"]
    summary = signals["contact"].reshape(len(t_plant), -1, SUMMARY_SIZE)
    touching = 0
    for k, name in enumerate(station.dome_geometry_ids):
        t = signals[f"{name}.true_wrench.t"]
        f_S = np.linalg.norm(signals[f"{name}.true_wrench"][:, :3], axis=1)
        f_W = np.linalg.norm(summary[np.searchsorted(t_plant, t), k, :3], axis=1)
        np.testing.assert_array_equal(t, t_plant[:-1])
        np.testing.assert_allclose(f_S, f_W, rtol=1e-9, atol=1e-12)
        touching += np.count_nonzero(np.abs(np.diff(f_W)) > 1e-3)
    assert touching > 10  # the force really moves between samples
