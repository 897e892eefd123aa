"""Stiffness classifier (seed 001 Table I): pure rule, thresholds, and the LeafSystem."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from tactile_drake.control.stiffness import (
    STIFFNESS_CLASSES, UNCLASSIFIED, ClassifierInputs, ClassifierState,
    StiffnessClassifier, StiffnessConfig, classify_stiffness, total_normal_force,
    update_classifier)

from step_counting import counting_steps

N = 41


@pytest.mark.parametrize("delta_F, expected", [
    (0.0, "soft"), (0.079, "soft"), (0.0799999, "soft"),
    (0.08, "hard"), (0.0800001, "hard"), (1.0, "hard")])
def test_paper_threshold_has_no_medium_band(delta_F, expected):
    assert classify_stiffness(delta_F) == expected


@pytest.mark.parametrize("delta_F, expected", [
    (0.049, "soft"), (0.05, "medium"), (0.1, "medium"), (0.149, "medium"),
    (0.15, "hard")])
def test_configurable_medium_band(delta_F, expected):
    assert classify_stiffness(delta_F, soft_below=0.05, hard_above=0.15) == expected


@pytest.mark.parametrize("kwargs", [
    dict(soft_below=-0.01), dict(hard_above=-1.0), dict(soft_below=0.2, hard_above=0.1),
    dict(velocity_ratios=(0.25, 1.0)), dict(velocity_ratios=(0.25, 0.0, 1.25)),
    dict(progress_time=0.0)])
def test_config_validation(kwargs):
    with pytest.raises(ValueError, match="stiffness"):
        StiffnessConfig(**kwargs)


def test_total_normal_force_sums_Fz():
    forces = np.zeros((N, 3))
    forces[:, 2] = 0.01
    forces[:, 0] = 5.0  # shear does not count
    assert total_normal_force(forces.ravel()) == pytest.approx(0.41)


def test_update_needs_two_samples_and_latches():
    config = StiffnessConfig()
    s = update_classifier(ClassifierState(), ClassifierInputs((0.05, 0.04), True), config)
    assert s.class_index == UNCLASSIFIED and s.reference_forces == (0.05, 0.04)
    # Finger 2: +0.16 N.
    s = update_classifier(s, ClassifierInputs((0.10, 0.20), True), config)
    assert STIFFNESS_CLASSES[s.class_index] == "hard" and s.velocity_ratio == 1.25
    assert update_classifier(s, ClassifierInputs((0.0, 0.0), False), config) == s


def test_update_drops_reference_when_flag_clears():
    config = StiffnessConfig()
    s = update_classifier(ClassifierState(), ClassifierInputs((0.05, 0.05), True), config)
    assert (update_classifier(s, ClassifierInputs((0.3, 0.3), False), config)
            == ClassifierState())


def _element_forces(total_Fz):
    forces = np.zeros((N, 3))
    forces[:, 2] = total_Fz / N
    return forces.ravel()


def test_system_contract():
    system = StiffnessClassifier()
    assert system.num_input_ports() == 3
    assert [system.get_input_port(i).get_name() for i in range(3)] == [
        "finger1_element_forces", "finger2_element_forces", "grasping"]
    assert system.get_input_port(0).size() == 3 * N
    assert system.get_input_port(2).size() == 1
    assert system.num_output_ports() == 2
    assert system.GetOutputPort("stiffness_class").size() == 1
    assert system.GetOutputPort("velocity_ratio").size() == 1
    context = system.CreateDefaultContext()
    assert system.get_step_state(context) == ClassifierState()
    assert system.GetOutputPort("stiffness_class").Eval(context)[0] == UNCLASSIFIED
    assert system.GetOutputPort("velocity_ratio").Eval(context)[0] == 0.0


def _run(delta_F, config=None):
    """Flag set from t = 0: samples at t = 0 (reference) and 0.1 s (ramped force)."""
    system = StiffnessClassifier(config)
    simulator = Simulator(system)
    context = simulator.get_mutable_context()
    system.GetInputPort("grasping").FixValue(context, [1.0])
    system.GetInputPort("finger1_element_forces").FixValue(context, _element_forces(0.1))
    system.GetInputPort("finger2_element_forces").FixValue(context, _element_forces(0.1))
    simulator.AdvanceTo(0.05)
    assert system.GetOutputPort("stiffness_class").Eval(context)[0] == UNCLASSIFIED
    system.GetInputPort("finger1_element_forces").FixValue(
        context, _element_forces(0.1 + delta_F))
    simulator.AdvanceTo(0.15)
    return (int(system.GetOutputPort("stiffness_class").Eval(context)[0]),
            system.GetOutputPort("velocity_ratio").Eval(context)[0])


@pytest.mark.parametrize("delta_F, label, ratio", [
    (0.02, "soft", 0.25), (0.075, "soft", 0.25), (0.085, "hard", 1.25),
    (0.5, "hard", 1.25)])
def test_system_classifies_around_threshold(delta_F, label, ratio):
    index, r = _run(delta_F)
    assert STIFFNESS_CLASSES[index] == label and r == ratio


def test_system_medium_band():
    index, ratio = _run(0.1, StiffnessConfig(soft_below=0.05, hard_above=0.15))
    assert STIFFNESS_CLASSES[index] == "medium" and ratio == 1.0


def test_system_waits_for_the_grasping_flag():
    system = StiffnessClassifier()
    simulator = Simulator(system)
    context = simulator.get_mutable_context()
    system.GetInputPort("grasping").FixValue(context, [0.0])
    for port in ("finger1_element_forces", "finger2_element_forces"):
        system.GetInputPort(port).FixValue(context, _element_forces(1.0))
    simulator.AdvanceTo(0.55)
    assert system.GetOutputPort("stiffness_class").Eval(context)[0] == UNCLASSIFIED


CountingClassifier = counting_steps(StiffnessClassifier)


def test_idle_and_latched_ticks_are_skipped():
    """Without the flag the first tick shows the classifier idle and the ones after are
    skipped while the flag stays clear, however the forces change; once latched, one
    tick shows it idle and no tick runs the step again."""
    system = CountingClassifier()
    simulator = Simulator(system)
    context = simulator.get_mutable_context()
    grasping = system.GetInputPort("grasping")
    forces = [system.GetInputPort(f"finger{k}_element_forces") for k in (1, 2)]
    grasping.FixValue(context, [0.0])
    for port in forces:
        port.FixValue(context, _element_forces(0.1))
    simulator.AdvanceTo(0.45)  # ticks at 0, 0.1, ..., 0.4
    assert system.steps == 1
    forces[0].FixValue(context, _element_forces(0.3))
    simulator.AdvanceTo(0.55)  # the forces it does not read changed: still skipped
    assert system.steps == 1
    grasping.FixValue(context, [1.0])
    simulator.AdvanceTo(0.65)  # the reference at 0.6
    forces[1].FixValue(context, _element_forces(0.5))
    simulator.AdvanceTo(0.75)  # +0.4 N on finger 2 at 0.7: hard
    assert system.steps == 3  # the reference at 0.6, the class at 0.7
    assert STIFFNESS_CLASSES[int(system.GetOutputPort("stiffness_class").Eval(
        context)[0])] == "hard"
    grasping.FixValue(context, [0.0])
    forces[1].FixValue(context, _element_forces(0.0))
    simulator.AdvanceTo(1.45)
    assert system.steps == 4
