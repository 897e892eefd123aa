"""The shared reading of logged signals: named views of truth and arm state, and the
per-element shapes of sensor signals."""

import numpy as np
import pytest

from tactile_drake.arm import geometry as geo
from tactile_drake.analysis.signals import (element_signal, finger_joint_angles,
                                            read_at_update, rising_edges, sample_at, truth)
from tactile_drake.control.arm_interface import ARM_Q, FINGER_Q, FINGERS_Q, joint_slice
from tactile_drake.station.truth_probe import TRUTH_FIELDS, TRUTH_SIZE, truth_slices, truth_view


def test_truth_view_names_every_field_without_copying():
    logged = np.arange(5 * TRUTH_SIZE, dtype=float).reshape(5, TRUTH_SIZE)
    view = truth_view(logged)
    assert view._fields == tuple(TRUTH_FIELDS)
    for name, s in truth_slices().items():
        assert np.shares_memory(getattr(view, name), logged)
        np.testing.assert_array_equal(getattr(view, name), logged[:, s])
    np.testing.assert_array_equal(truth_view(logged[2]).p_AG_O, logged[2, 9:12])


def test_truth_view_rejects_a_vector_of_another_size():
    with pytest.raises(ValueError, match="expected 27 values"):
        truth_view(np.zeros((3, 20)))


def test_truth_returns_times_and_fields():
    signals = {"truth": np.ones((2, TRUTH_SIZE)), "truth.t": np.array([0.0, 0.025])}
    t, true = truth(signals)
    assert t.tolist() == [0.0, 0.025] and true.f_W_dome2.shape == (2, 3)


def test_joint_slices_follow_the_plant_position_names():
    names = np.array(geo.ALL_JOINTS)
    assert tuple(names[ARM_Q]) == geo.ARM_JOINTS
    assert tuple(names[FINGER_Q[2]]) == geo.finger_joint_names(2)
    assert tuple(names[FINGERS_Q]) == geo.finger_joint_names(1) + geo.finger_joint_names(2)
    with pytest.raises(ValueError, match="not consecutive"):
        joint_slice(("shoulder_yaw", "elbow"))


def test_finger_joint_angles_of_one_state_and_of_a_log():
    arm_state = np.arange(2 * 22, dtype=float).reshape(2, 22)
    np.testing.assert_array_equal(finger_joint_angles(arm_state, 1), arm_state[:, 5:8])
    np.testing.assert_array_equal(finger_joint_angles(arm_state[1], 2), arm_state[1, 8:11])


def test_element_signal_splits_rows_into_elements():
    F = np.arange(2 * 41 * 3, dtype=float).reshape(2, -1)
    signals = {"s.measured_forces": F, "s.measured_forces.t": np.array([0.1, 0.2]),
               "s.displacements": F[:, :82], "s.displacements.t": np.array([0.1, 0.2])}
    t, values = element_signal(signals, "s", "measured_forces")
    assert values.shape == (2, 41, 3) and values[1, 0, 2] == F[1, 2]
    assert element_signal(signals, "s", "displacements")[1].shape == (2, 41, 2)


def test_rising_edges_mark_where_a_mask_turns_true():
    mask = np.array([1, 1, 0, 1, 0, 0, 1, 1], bool)
    np.testing.assert_array_equal(rising_edges(mask), [1, 0, 0, 1, 0, 0, 1, 0])
    assert not rising_edges(np.zeros(3, bool)).any()


def test_an_update_reads_the_sample_before_its_instant_a_plot_the_one_at_it():
    t = np.array([0.0, 0.1, 0.2])
    values = np.array([10.0, 11.0, 12.0])
    np.testing.assert_array_equal(sample_at(t, values, [0.1, 0.15, 0.3]), [11, 11, 12])
    np.testing.assert_array_equal(read_at_update(t, values, [0.1, 0.15, 0.3]), [10, 11, 12])
    assert read_at_update(t, values, 0.0) == 10.0  # nothing earlier: the first sample
