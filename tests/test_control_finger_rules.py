"""The finger controller's exchangeable rules (finger_rules.py), each on fixed inputs."""

import numpy as np
import pytest

from tactile_drake.control import finger_rules as rules

DR = 0.004e-3  # m, dr_L


@pytest.mark.parametrize("x_AG, fires", [(-0.005e-3, True), (-0.003e-3, False),
                                         (+0.005e-3, False), (0.0, False)])
def test_slip_direction_releases_on_minus_x_AG_slip_beyond_dr_L(x_AG, fires):
    slip_AG = np.zeros((2, 3))
    slip_AG[1] = (x_AG, 0.01e-3, 0.0)  # a sideways part never counts
    assert rules.slip_direction_release(slip_AG, DR) is fires


@pytest.mark.parametrize("finger1, finger2, either, both", [
    (-0.005e-3, 0.0, True, False),         # one patch: a held object's swing
    (-0.005e-3, -0.0045e-3, True, True),   # the ground pushes it up through both
    (-0.005e-3, +0.005e-3, True, False)])  # a twist: the patches opposite ways
def test_the_slip_direction_on_either_finger_or_on_both(finger1, finger2, either, both):
    slip_AG = np.zeros((2, 3))
    slip_AG[:, 0] = finger1, finger2
    assert rules.slip_direction_release(slip_AG, DR) is either
    assert rules.slip_direction_release(slip_AG, DR, "either") is either
    assert rules.slip_direction_release(slip_AG, DR, "both") is both


@pytest.mark.parametrize("moment, reference, turns", [
    (3.5e-4, 1.8e-4, True),     # the weight's torque grown 1.7e-4 N m away from zero
    (-3.5e-4, -1.8e-4, True),   # on the other side
    (2.8e-4, 1.8e-4, False),    # within 1.5e-4 N m: the reading's noise is ~2e-5
    (1.0e-4, 3.0e-4, False),    # swinging back under the pinch: a hanging object
    (1.6e-4, -0.1e-4, True),    # through zero and beyond it
    (float("nan"), 1.8e-4, False)])
def test_an_object_turns_over_the_pinch_when_the_weights_torque_grows(
        moment, reference, turns):
    assert rules.turning_over(moment, reference, 1.5e-4) is turns


def test_grip_load_sums_normal_forces_and_the_shear_along_its_reference():
    reference = np.array([[0.0, -0.05, 0.0], [0.0, 0.0, 0.0]])  # finger 2 carried none
    shear_S = np.array([[0.01, -0.04, 0.0], [0.0, -0.03, 0.0]])
    np.testing.assert_allclose(rules.grip_load([0.5, 0.6], shear_S, reference), [1.1, 0.04])
    np.testing.assert_allclose(rules.grip_load([0.5, 0.6], reference, reference), [1.1, 0.05])
    # The ground pushing the object up through the grip reverses the shear: negative.
    np.testing.assert_allclose(rules.grip_load([0.5, 0.6], -2 * reference, reference),
                               [1.1, -0.1])


@pytest.mark.parametrize("load, fires", [
    ((1.1, 0.1), False),    # the load when the watch started
    ((0.56, 0.051), False),  # both still above half
    ((0.54, 0.1), True),     # the squeeze fell by more than half
    ((1.1, 0.049), True),    # the ground took the weight: the shear fell
    ((1.3, 0.2), False)])    # a re-push or more load: no
def test_force_drop_releases_when_normal_or_shear_falls_by_the_fraction(load, fires):
    assert rules.force_drop_release(load, np.array([1.1, 0.1]), 0.5) is fires


def test_force_drop_with_no_reference_load_never_fires():
    assert not rules.force_drop_release((0.0, 0.0), np.zeros(2), 0.5)


@pytest.mark.parametrize("x_AG, fires", [(0.180, False), (0.1999, False), (0.200, True),
                                         (0.215, True)])
def test_known_height_releases_at_the_believed_table_top(x_AG, fires):
    """Grasped at x_AG = 0.220 m (on the floor), table believed 20 mm high: x_AG 0.200."""
    assert rules.known_height_release(x_AG, 0.220, 0.020) is fires


def test_known_height_on_the_floor_releases_back_at_the_grasp_height():
    assert not rules.known_height_release(0.2199, 0.220, 0.0)
    assert rules.known_height_release(0.220, 0.220, 0.0)


def test_grip_setpoints():
    assert rules.grip_setpoint("classified", 0.5, 1.2, 0.25) == (0.5, 0.25)
    assert rules.grip_setpoint("fixed", 0.5, 1.2, 0.25) == (1.2, 1.0)
    assert rules.repushes_on_slip("classified") and not rules.repushes_on_slip("fixed")


def test_predicted_force_extrapolates_the_rise_and_never_a_fall():
    np.testing.assert_allclose(rules.predicted_force([1.2, 0.8], [0.8, 0.4], 2.0),
                               [2.0, 1.6])
    # A falling force is predicted to stay where it is, not to keep falling.
    np.testing.assert_allclose(rules.predicted_force([1.0, 1.5], [1.4, 1.5], 2.0),
                               [1.0, 1.5])


@pytest.mark.parametrize("predicted, scale", [
    (0.5, 1.0), (1.2, 1.0),   # at least a band below F2: full speed
    (1.5, 0.5), (1.8, 0.0),   # slowing over the band, stopped at F2
    (2.5, 0.0)])
def test_closing_slows_over_the_band_below_F2_and_stops_at_it(predicted, scale):
    np.testing.assert_allclose(rules.closing_scale([predicted, 0.0], 1.8, 0.6),
                               [scale, 1.0])


def test_a_finger_predicted_past_F2_opens():
    np.testing.assert_array_equal(rules.passes_limit([1.81, 1.8], 1.8), [True, False])


@pytest.mark.parametrize("x_AG, relaxed, carrying, rise, fires", [
    ((-5, -6), True, True, 0.02, True),    # met something while carried
    ((-5, -6), False, True, 0.02, False),  # the fingers' own push, not slip
    ((-5, -6), True, False, 0.02, False),  # descending: the release rule's business
    ((-5, -6), True, True, 0.005, False),  # still leaving the floor it stood on
    ((-5, +5), True, True, 0.02, False),   # a twist in the pinch, not a push from below
    ((+5, +5), True, True, 0.02, False),   # sliding out of the grip: the hold re-pushes
    ((-3, -3), True, True, 0.02, False)])  # below dr_L
def test_carry_contact_is_relaxed_minus_x_AG_slip_on_both_fingers_while_carrying(
        x_AG, relaxed, carrying, rise, fires):
    slip_AG = np.zeros((2, 3))
    slip_AG[:, 0] = np.array(x_AG) * 1e-6
    assert rules.carry_contact(slip_AG, DR, relaxed, carrying, rise, 0.01) is fires


@pytest.mark.parametrize("x_AG, carrying, rise, watching", [
    ((-5, 0), True, 0.02, True),    # pushed, or twisted: not falling
    ((+5, -5), True, 0.02, False),  # one finger slides out of the grip
    ((+3, +3), True, 0.02, True),   # below dr_L
    ((-5, 0), False, 0.02, False),  # not carrying
    ((-5, 0), True, 0.005, False)])  # still leaving its floor
def test_watching_carry_is_a_carry_clear_of_the_floor_without_slip_out_of_the_grip(
        x_AG, carrying, rise, watching):
    slip_AG = np.zeros((2, 3))
    slip_AG[:, 0] = np.array(x_AG) * 1e-6
    assert rules.watching_carry(carrying, rise, 0.01, slip_AG, DR) is watching


def test_centre_of_mass_offset_is_the_moment_about_y_AG_over_the_weight():
    # Hanging 8 mm along z_AG: the domes carry p x (W x_AG) = 8 mm * W * y_AG.
    W, d = 0.37, 0.008
    moment = np.cross([0.0, 0.0, d], [W, 0.0, 0.0])
    assert rules.centre_of_mass_offset(moment, np.array([W, 0.0, 0.0]), 0.02) \
        == pytest.approx(d)
    assert rules.centre_of_mass_offset(-moment, np.array([W, 0.0, 0.0]), 0.02) \
        == pytest.approx(-d)
    # Moments about x_AG and z_AG (a squeeze off the pinch axis) do not move it.
    assert rules.centre_of_mass_offset(moment + [0.01, 0.0, -0.02],
                                       np.array([W, 0.1, 0.0]), 0.02) == pytest.approx(d)
    # No weight carried (resting on its floor, or pushed up): nothing read.
    assert np.isnan(rules.centre_of_mass_offset(moment, np.array([0.01, 0, 0]), 0.02))
    assert np.isnan(rules.centre_of_mass_offset(moment, np.array([-W, 0, 0]), 0.02))


@pytest.mark.parametrize("offset, before, turns", [
    (0.008, 0.009, True), (-0.005, -0.004, True),
    (0.008, -0.009, False),        # one sign on both samples
    (0.008, 0.002, False),         # both beyond the threshold
    (0.008, float("nan"), False),  # the sample before was not read
    (float("nan"), 0.008, False)])
def test_pivoting_needs_two_still_readings_beyond_the_offset_with_one_sign(offset, before,
                                                                         turns):
    assert rules.pivoting(offset, before, 0.003) is turns


@pytest.mark.parametrize("slip_x, still, rise, felt", [
    (-0.005e-3, True, 0.0, True),    # the floor pushes it up through the grip
    (-0.005e-3, False, 0.0, False),  # the fingers' own motion, not the floor
    (+0.005e-3, True, 0.0, False),   # sliding out is not the floor
    (0.0, False, 0.08, True),        # pressed into the fingers, fingers still
    (0.0, True, 0.03, False)])
def test_floor_felt_by_slip_toward_minus_x_AG_or_a_force_rise(slip_x, still, rise, felt):
    slip = np.array([[slip_x, 0.0, 0.0], [0.0, 0.0, 0.0]])
    forces = np.array([1.2 + rise, 1.2])
    assert rules.floor_felt(slip, DR, still, forces, np.array([1.2, 1.2]), 0.05) is felt


@pytest.mark.parametrize("rule, ratio, expected", [
    ("classified", 0.25, 0.25), ("fast", 0.25, 1.0), ("fast", 1.0, 1.0),
    ("fast", 1.25, 1.25), ("classified", 1.25, 1.25)])
def test_a_fast_hold_repush_closes_at_v_p_at_least(rule, ratio, expected):
    assert rules.hold_repush_ratio(rule, ratio) == expected
