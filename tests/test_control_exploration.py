"""Exploration controller (seed 002): the LeafSystem's contract, the Touch block and the
CLOSE / HOLD / OPEN regulation of the pure step, and a closed loop against a scripted
spring world that slides a sinusoidal profile past the fingers, scored by the contour
metrics."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from tactile_drake.arm import geometry as geo
from tactile_drake.analysis.exploration_metrics import (contour_errors,
                                                       reconstruct_contour, share_in_band)
from tactile_drake.control.exploration import (
    ExplorationConfig, ExplorationController, ExplorationFlag, ExplorationInputs,
    ExplorationState, exploration_step, surface_gap)
from tactile_drake.control.periodic_step import bit_identical
from tactile_drake.experiments.sinusoid_profile import SinusoidProfile

from step_counting import counting_steps

N = 41
CONFIG = ExplorationConfig()
DT = CONFIG.period
R = geo.DOME_RADIUS
STEP = CONFIG.repush_speed * DT  # m per tick at v_p
SAMPLE_TICKS = 4  # the sensor samples every 100 ms, four 25 ms ticks
IN_BAND = 0.5 * (CONFIG.lower_force + CONFIG.upper_force)


def _forces(F1=0.0, F2=0.0):
    """Element forces (2, N, 3): each finger's normal force spread over two elements."""
    forces = np.zeros((2, N, 3))
    forces[:, 0, 2] = 0.5 * F1, 0.5 * F2
    forces[:, 5, 2] = 0.5 * F1, 0.5 * F2
    return forces


def _displacements(d1=0.0, d2=0.0):
    """Displacements (2, N, 2): element 7 of each finger moves (d, d) / sqrt(2), |d|."""
    displacements = np.zeros((2, N, 2))
    displacements[:, 7] = np.outer([d1, d2], [1.0, 1.0]) / np.sqrt(2)
    return displacements


def _step(state, forces=(0.0, 0.0), displacements=(0.0, 0.0), sample=0.0,
          config=CONFIG):
    inputs = ExplorationInputs(_forces(*forces), _displacements(*displacements), sample)
    return exploration_step(state, inputs, config)


def _touched(x=(0.02, -0.02), flag=ExplorationFlag.HOLD):
    return ExplorationState((flag, flag), np.array(x, float), last_sample=0.0)


INPUTS = {"finger1_element_forces": 3 * N, "finger2_element_forces": 3 * N,
          "finger1_displacements": 2 * N, "finger2_displacements": 2 * N,
          "sensor_sample": 1}
OUTPUTS = {"fingertip_targets": 2, "flags": 2, "touched": 1}


def test_system_contract():
    system = ExplorationController()
    assert system.num_input_ports() == len(INPUTS)
    for name, size in INPUTS.items():
        assert system.GetInputPort(name).size() == size
    assert system.num_output_ports() == len(OUTPUTS)
    for name, size in OUTPUTS.items():
        assert system.GetOutputPort(name).size() == size
    context = system.CreateDefaultContext()
    np.testing.assert_array_equal(system.GetOutputPort("fingertip_targets").Eval(context),
                                  CONFIG.initial_fingertip_x_FG)
    np.testing.assert_array_equal(system.GetOutputPort("flags").Eval(context),
                                  [ExplorationFlag.APPROACH] * 2)
    assert system.GetOutputPort("touched").Eval(context)[0] == 0.0


def test_system_approaches_then_touches_and_holds():
    """Two updates without contact close at v_p; a new sample with finger 1 in band and
    finger 2 slipping touches both, finger 1 holds, finger 2 keeps closing."""
    system = ExplorationController()
    simulator = Simulator(system)
    context = simulator.get_mutable_context()
    values = dict(finger1_element_forces=np.zeros(3 * N),
                  finger2_element_forces=np.zeros(3 * N),
                  finger1_displacements=np.zeros(2 * N),
                  finger2_displacements=np.zeros(2 * N), sensor_sample=[0.0])
    for name, value in values.items():
        system.GetInputPort(name).FixValue(context, value)
    targets = system.GetOutputPort("fingertip_targets")
    simulator.AdvanceTo(1.5 * DT)  # updates at t = 0, DT
    np.testing.assert_allclose(targets.Eval(context),
                               [0.035 - 2 * STEP, -0.035 + 2 * STEP], atol=1e-15)
    system.GetInputPort("finger1_element_forces").FixValue(
        context, _forces(IN_BAND, 0.0)[0].ravel())
    system.GetInputPort("finger2_displacements").FixValue(
        context, _displacements(0.0, 2 * CONFIG.touch_displacement)[1].ravel())
    system.GetInputPort("sensor_sample").FixValue(context, [1.0])
    simulator.AdvanceTo(2.5 * DT)
    np.testing.assert_array_equal(system.GetOutputPort("flags").Eval(context),
                                  [ExplorationFlag.HOLD, ExplorationFlag.CLOSE])
    assert system.GetOutputPort("touched").Eval(context)[0] == 1.0
    np.testing.assert_allclose(targets.Eval(context),
                               [0.035 - 2 * STEP, -0.035 + 3 * STEP], atol=1e-15)


CountingController = counting_steps(ExplorationController)


def test_holding_ticks_between_samples_are_skipped_and_match_the_pure_step():
    """A new sample every 4 ticks; both fingers approach, then from tick 8 finger 1 is in
    the band and finger 2 below it, and from tick 20 both are in it. Every tick's state
    is bit-identical to stepping exploration_step on every tick, and once both hold,
    the two ticks after the first of each sample are skipped."""
    system = CountingController()
    simulator = Simulator(system)
    context = simulator.get_mutable_context()
    reference = system.get_step_state(context)
    for tick in range(40):
        sample = np.float64(tick // SAMPLE_TICKS)  # a scalar as the port gives it
        forces = _forces(*((0.0, 0.0) if tick < 8 else (IN_BAND, 0.0) if tick < 20
                           else (IN_BAND, IN_BAND)))
        displacements = _displacements()
        for k in (0, 1):
            system.GetInputPort(f"finger{k + 1}_element_forces").FixValue(
                context, forces[k].ravel())
            system.GetInputPort(f"finger{k + 1}_displacements").FixValue(
                context, displacements[k].ravel())
        system.GetInputPort("sensor_sample").FixValue(context, [sample])
        simulator.AdvanceTo((tick + 0.5) * DT)  # the update at tick * DT
        reference = exploration_step(
            reference, ExplorationInputs(forces, displacements, sample), CONFIG)
        assert bit_identical(system.get_step_state(context), reference), tick
        np.testing.assert_array_equal(
            system.GetOutputPort("fingertip_targets").Eval(context),
            reference.fingertip_x_FG)
    assert reference.flags == (ExplorationFlag.HOLD,) * 2
    # Ticks 20-39 (five samples) both hold: two ticks of each sample skipped.
    assert system.steps <= 40 - 2 * 5


@pytest.mark.parametrize("kwargs, field", [
    (dict(lower_force=0.0), "lower_force"), (dict(upper_force=-0.2), "upper_force"),
    (dict(lower_force=0.3), "F1 < upper_force F2"),
    (dict(touch_displacement=0.0), "touch_displacement"),
    (dict(repush_speed=0.0), "repush_speed"), (dict(approach_speed=-1.0), "approach"),
    (dict(period=0.0), "period"), (dict(dome_radius=0.0), "dome_radius"),
    (dict(min_width=-0.001), "min_width"),
    (dict(initial_fingertip_x_FG=(0.009, -0.009)), "initial_fingertip_x_FG"),
    (dict(initial_fingertip_x_FG=(-0.035, 0.035)), "initial_fingertip_x_FG")])
def test_config_validation(kwargs, field):
    with pytest.raises(ValueError, match=f"exploration(: |.controller.).*{field}"):
        ExplorationConfig(**kwargs)


def test_approach_closes_both_fingers_at_the_approach_speed():
    state = ExplorationState.initial(CONFIG)
    for _ in range(3):
        state = _step(state)
    assert state.flags == (ExplorationFlag.APPROACH,) * 2 and not state.touched
    np.testing.assert_allclose(state.fingertip_x_FG, [0.035 - 3 * STEP, -0.035 + 3 * STEP],
                               atol=1e-15)


def test_touch_from_displacement_above_dr_on_a_new_sample_only():
    dr = CONFIG.touch_displacement
    state = _step(ExplorationState.initial(CONFIG), sample=0.0)
    state = _step(state, displacements=(2 * dr, 0.9 * dr), sample=0.0)
    assert state.flags == (ExplorationFlag.APPROACH,) * 2  # same sample: no event
    state = _step(state, displacements=(2 * dr, 0.9 * dr), sample=1.0)
    assert state.flags == (ExplorationFlag.CLOSE, ExplorationFlag.APPROACH)
    assert not state.touched
    out = _step(state, displacements=(0.0, 1.1 * dr), sample=2.0)
    assert out.flags == (ExplorationFlag.CLOSE,) * 2 and out.touched


def test_touch_from_force_above_F1():
    state = ExplorationState.initial(CONFIG)
    out = _step(state, forces=(CONFIG.lower_force, 1.01 * CONFIG.lower_force))
    assert out.flags == (ExplorationFlag.APPROACH, ExplorationFlag.HOLD)


@pytest.mark.parametrize("force, flag, closing", [
    (0.0, ExplorationFlag.CLOSE, STEP), (CONFIG.lower_force, ExplorationFlag.CLOSE, STEP),
    (1.01 * CONFIG.lower_force, ExplorationFlag.HOLD, 0.0),
    (CONFIG.upper_force, ExplorationFlag.HOLD, 0.0),
    (1.01 * CONFIG.upper_force, ExplorationFlag.OPEN, -STEP)])
@pytest.mark.parametrize("finger", [1, 2])
def test_after_touch_the_force_band_sets_each_fingers_motion(force, flag, closing, finger):
    """The finger with `force` moves as its flag says; the other one, in band, holds."""
    forces = [IN_BAND, IN_BAND]
    forces[finger - 1] = force
    out = _step(_touched(), forces=forces)
    expected_flags = [ExplorationFlag.HOLD] * 2
    expected_flags[finger - 1] = flag
    assert out.flags == tuple(expected_flags)
    expected_x = np.array([0.02, -0.02])
    expected_x[finger - 1] -= np.array([1.0, -1.0])[finger - 1] * closing
    np.testing.assert_allclose(out.fingertip_x_FG, expected_x, atol=1e-15)


def test_closing_stops_at_the_minimum_width():
    """Two closing fingers share what is left above min_width and stop there, the flags
    staying CLOSE; a lone closing finger takes all of it. The pair is off-centre."""
    x2 = 0.004 - R  # finger 2's dome surface at x_FG = +4 mm
    state = _touched(x=(x2 + 2 * R + CONFIG.min_width + 1.5 * STEP, x2))
    state = _step(state, forces=(0.0, 0.0))
    np.testing.assert_allclose(state.fingertip_x_FG,
                               [x2 + 2 * R + CONFIG.min_width + 0.75 * STEP,
                                x2 + 0.75 * STEP], atol=1e-15)
    state = _step(state, forces=(0.0, 0.0))
    assert surface_gap(*state.fingertip_x_FG, R) == pytest.approx(CONFIG.min_width)
    assert state.flags == (ExplorationFlag.CLOSE,) * 2
    opened = _step(state, forces=(0.0, 1.5 * CONFIG.upper_force))
    np.testing.assert_allclose(opened.fingertip_x_FG,
                               state.fingertip_x_FG + [0.0, -STEP], atol=1e-15)
    lone = _touched(x=(x2 + 2 * R + CONFIG.min_width + 0.5 * STEP, x2))
    out = _step(lone, forces=(0.0, IN_BAND))
    np.testing.assert_allclose(out.fingertip_x_FG, [x2 + 2 * R + CONFIG.min_width, x2],
                               atol=1e-15)


def test_closing_stops_at_the_minimum_width_during_approach():
    state = ExplorationState(
        (ExplorationFlag.APPROACH,) * 2,
        np.array([R + 0.5 * CONFIG.min_width + 0.4 * STEP,
                  -R - 0.5 * CONFIG.min_width - 0.4 * STEP]))
    out = _step(state)
    assert surface_gap(*out.fingertip_x_FG, R) == pytest.approx(CONFIG.min_width)


def _world_forces(s, x_FG, profile, centre, stiffness):
    """Each finger's normal force (N): a spring on the dome's penetration, measured along
    x_FG, into the profile's surface at s of an object centred at x_FG = centre."""
    half = profile.half_width(s)
    penetration = np.array([centre + half + R - x_FG[0], x_FG[1] - (centre - half - R)])
    return stiffness * np.clip(penetration, 0.0, None)


def test_closed_loop_follows_a_sinusoidal_profile():
    """A scripted world: the object (centred off the FG origin) slides past the fingers
    at 0.5 mm/s once both touched; the 100 ms sensor reports each finger's spring force
    (1 N/mm on its dome's penetration) on one element, and the element's displacement
    per sample equal to the change of penetration. One profile period, convex to
    concave to convex."""
    profile = SinusoidProfile()
    arm_speed, stiffness, centre = 0.0005, 1000.0, 0.002
    state = ExplorationState.initial(CONFIG)
    forces, s, t_touch = np.zeros(2), 0.0, None
    log = []
    for tick in range(int(round((profile.period / arm_speed + 20.0) / DT))):
        t = tick * DT
        if t_touch is not None:
            s = arm_speed * (t - t_touch)
        if s > profile.period:
            break
        if tick % SAMPLE_TICKS == 0:
            new_forces = _world_forces(s, state.fingertip_x_FG, profile, centre, stiffness)
            displacement = (new_forces - forces) / stiffness
            forces = new_forces
            inputs = ExplorationInputs(_forces(*forces), _displacements(*displacement),
                                       float(tick))
        state = exploration_step(state, inputs, CONFIG)
        if state.touched and t_touch is None:
            t_touch = t
        log.append((s, *state.fingertip_x_FG, *forces, t_touch is not None))
    s, x1, x2, F1, F2, touched = np.array(log).T
    settled = touched.astype(bool) & (s > 0.002)
    assert s[settled].max() > 0.99 * profile.period
    surfaces = reconstruct_contour(x1, x2, R)
    errors = contour_errors(s, surfaces.sum(axis=0), profile, settled)
    assert errors["rms_mm"] < 0.35 and errors["max_mm"] < 0.5
    assert errors["explored_length_mm"] > 0.98 * profile.period * 1e3
    finger1_error = surfaces[0, settled] - (centre + profile.half_width(s[settled]))
    finger2_error = surfaces[1, settled] - (profile.half_width(s[settled]) - centre)
    assert np.sqrt(np.mean(finger1_error ** 2)) < 0.25e-3
    assert np.sqrt(np.mean(finger2_error ** 2)) < 0.25e-3
    for force in (F1, F2):
        assert share_in_band(force[settled], CONFIG.lower_force, CONFIG.upper_force) > 0.8
