"""Metrics of the stiffness run (seed 001 §III A, Fig. 4), from its logged signals alone.

The run grasps each object of `scenario.stiffness_experiment.objects` in its own
simulation; its signals are stored under '<object>.<signal>' (see `object_signals`).

Delta F is recomputed from the logs by replaying `update_classifier` on exactly what
the StiffnessClassifier read: at each classifier time t_k = k * progress_time, every
system reads the others' state before their updates at t_k, i.e. the samples stamped
before t_k (`read_at_update`). So the classifier at t_k saw each finger's total measured
normal force F_k (sum of the elements' F_z) of the last sensor sample before t_k and
`classify_request` = (the finger mode before t_k is CLASSIFY). Delta F = max over
fingers of F_k(t_latch) - F_k(t_ref), t_ref the first update with the request set,
t_latch the next one.
"""

import numpy as np

from tactile_drake.arm import geometry as geo
from tactile_drake.analysis.signals import (LIFTED_MM, SENSORS, dome_force_peaks, first_time,
                                            read_at_update, truth)
from tactile_drake.control.finger_controller import FingerMode
from tactile_drake.control.handshake import FingerStatus
from tactile_drake.control.stiffness import (STIFFNESS_CLASSES, UNCLASSIFIED,
                                             ClassifierInputs, ClassifierState,
                                             total_normal_force, update_classifier)
from tactile_drake.station.objects import OBJECTS

TIME_TOLERANCE_S = 1e-6  # log times and classifier times are the same grid up to rounding


def object_signals(signals, name):
    """The signals of one object's simulation, without the '<name>.' prefix."""
    prefix = f"{name}."
    return {k[len(prefix):]: v for k, v in signals.items() if k.startswith(prefix)}


def finger_total_normal_forces(signals, finger):
    """(t (T,) s, F_k (T,) N): finger k's total measured normal force per logged sample."""
    name = SENSORS[finger - 1]
    t = signals[f"{name}.measured_forces.t"]
    F = signals[f"{name}.measured_forces"]
    return t, np.array([total_normal_force(row) for row in F])


def replay_classifier(signals, config):
    """Replay the StiffnessClassifier on the logs (module docstring).

    Returns (delta_F_N, class_index, t_latch_s); (None, UNCLASSIFIED, None) if it never
    latched. `config` is the scenario's StiffnessConfig.
    """
    totals = [finger_total_normal_forces(signals, k) for k in geo.FINGER_NAMES]
    t_mode = signals["finger_controller.mode.t"]
    mode = signals["finger_controller.mode"][:, 0]
    end = min(t_mode[-1], *(t[-1] for t, _ in totals))
    state = ClassifierState()
    for k in range(int(np.floor(end / config.progress_time + TIME_TOLERANCE_S)) + 1):
        t = k * config.progress_time - TIME_TOLERANCE_S
        forces = [float(read_at_update(t_F, F, t)) for t_F, F in totals]
        grasping = int(round(read_at_update(t_mode, mode, t))) == FingerMode.CLASSIFY
        new = update_classifier(state, ClassifierInputs(forces, grasping), config)
        if new.class_index != UNCLASSIFIED:
            delta_F = max(f - f0 for f, f0 in zip(forces, state.reference_forces))
            return delta_F, new.class_index, k * config.progress_time
        state = new
    return None, UNCLASSIFIED, None


def object_metrics(signals, scenario, name):
    """The metrics of one object's grasp (signals without the object prefix)."""
    delta_F, replayed, t_latch = replay_classifier(signals, scenario.stiffness)
    logged = int(signals["stiffness_classifier.stiffness_class"][-1, 0])
    tc = signals["finger_controller.mode.t"]
    mode = signals["finger_controller.mode"][:, 0]
    status = signals["finger_controller.status"][:, 0]
    _, true = truth(signals)
    rise_mm = (true.p_AG_O[0, 0] - true.p_AG_O[:, 0]) * 1e3  # up is -x_AG
    peak_true, peak_contact = dome_force_peaks(true)
    peak_measured = [float(finger_total_normal_forces(signals, k)[1].max())
                     for k in geo.FINGER_NAMES]
    expected = OBJECTS[name].stiffness
    stiffness_class = STIFFNESS_CLASSES[logged] if logged != UNCLASSIFIED else "unclassified"
    return {
        "delta_F_N": delta_F,
        "stiffness_class": stiffness_class,
        "expected_class": expected,
        "class_correct": stiffness_class == expected,
        "replay_matches_classifier": replayed == logged,
        "contact_time_s": first_time(tc, mode == FingerMode.CLASSIFY),
        "classified_time_s": t_latch,
        "grasp_ended_time_s": first_time(tc, status == FingerStatus.GRASPING_ENDED),
        "emergency_stop_time_s": first_time(tc, mode == FingerMode.EMERGENCY_STOP),
        "lifted": bool(rise_mm.max() > LIFTED_MM),
        "max_lift_mm": float(rise_mm.max()),
        "peak_total_normal_force_N": peak_true,
        "peak_contact_force_N": peak_contact,
        "peak_measured_total_normal_force_N": peak_measured,
    }


def compute(signals, scenario):
    objects = {name: object_metrics(object_signals(signals, name), scenario, name)
               for name in scenario.stiffness_experiment.objects}
    return {"objects": objects,
            "classes_correct": all(m["class_correct"] for m in objects.values()),
            "hard_threshold_N": scenario.stiffness.hard_above,
            "soft_threshold_N": scenario.stiffness.soft_below}
