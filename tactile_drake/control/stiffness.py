"""Object stiffness from the normal-force increment at incipient grasp (seed 001 §IV,
Table I): Delta F over the progress time Delta t = 0.1 s picks soft / medium / hard,
which sets the re-push velocity ratio (0.25, 1.00, 1.25).

Seed 001 prints a single threshold, "soft < 0.08 N < hard", so with the defaults the
medium band is empty: Delta F < 0.08 N is soft, Delta F >= 0.08 N is hard. Set
`soft_below < hard_above` to open a medium band [soft_below, hard_above).
"""

import dataclasses as dc

import numpy as np

from tactile_drake.control.periodic_step import PeriodicStep
from tactile_drake.ranges import Range, check_fields, listed, ranged

STIFFNESS_CLASSES = ("soft", "medium", "hard")
UNCLASSIFIED = -1  # class index before the classifier has latched


@dc.dataclass
class StiffnessConfig:
    """Thresholds of the stiffness classifier (seed 001 Table I).

    soft_below, hard_above: N, compared with Delta F, the largest per-finger increment
        of the finger's total measured normal force over one progress time.
    velocity_ratios: re-push velocity ratio for (soft, medium, hard), multiplies v_p.
    progress_time: s, Delta t; also the classifier's update period.
    """
    soft_below: float = ranged(0.08, 0, 10.0, "N")
    hard_above: float = ranged(0.08, 0, 10.0, "N")
    velocity_ratios: list[float] = listed([0.25, 1.00, 1.25], Range(0, 10, low_open=True), 3,
                                          names="(soft, medium, hard)")
    progress_time: float = ranged(0.1, 0.01, 10, "s")

    def __post_init__(self):
        self.validate()

    def validate(self):
        """Raise ScenarioError naming the first field outside its range, ValueError if
        the thresholds cross (also after YAML loading, which sets fields one by one)."""
        check_fields(self, "stiffness")
        if self.soft_below > self.hard_above:
            raise ValueError("stiffness: need soft_below <= hard_above, got "
                             f"{self.soft_below} > {self.hard_above}")


def classify_stiffness(delta_F, soft_below=0.08, hard_above=0.08):
    """'soft' if delta_F < soft_below, 'hard' if delta_F >= hard_above, else 'medium'.

    delta_F: N, normal-force increment over the progress time.
    """
    if delta_F < soft_below:
        return "soft"
    if delta_F >= hard_above:
        return "hard"
    return "medium"


def total_normal_force(element_forces):
    """A finger's total measured normal force (N): the sum of the elements' F_z.

    element_forces: (N, 3) or its row-major flattening, rows (F_x, F_y, F_z) per element.
    """
    return float(np.sum(np.asarray(element_forces, dtype=float).reshape(-1, 3)[:, 2]))


@dc.dataclass(frozen=True)
class ClassifierState:
    """class_index: UNCLASSIFIED or an index into STIFFNESS_CLASSES (latched once set).
    velocity_ratio: the class's re-push ratio, 0 while unclassified.
    reference_forces: N, each finger's total normal force at the first sample with the
        grasping flag set; None until then."""
    class_index: int = UNCLASSIFIED
    velocity_ratio: float = 0.0
    reference_forces: tuple | None = None


@dc.dataclass(frozen=True)
class ClassifierInputs:
    """finger_normal_forces: each finger's total measured normal force F_k (N);
    grasping: the finger controller waits for a class."""
    finger_normal_forces: tuple
    grasping: bool


def update_classifier(state, inputs, config):
    """One classifier sample (every progress time): returns the next ClassifierState.

    While `inputs.grasping` (the fingers touch the object and wait for a class), the
    first sample stores the reference forces and the next one computes
    Delta F = max over fingers of (force - reference) and latches the class. A sample
    without the flag drops an unused reference. A latched class never changes. Each
    input is read only where it decides, so a latched or idle classifier's ticks are
    skipped (periodic_step.py).
    """
    if state.class_index != UNCLASSIFIED:
        return state
    if not inputs.grasping:
        return ClassifierState()
    forces = tuple(float(f) for f in inputs.finger_normal_forces)
    if state.reference_forces is None:
        return ClassifierState(reference_forces=forces)
    delta_F = max(f - f0 for f, f0 in zip(forces, state.reference_forces))
    index = STIFFNESS_CLASSES.index(
        classify_stiffness(delta_F, config.soft_below, config.hard_above))
    return dc.replace(state, class_index=index,
                      velocity_ratio=config.velocity_ratios[index])


class StiffnessClassifier(PeriodicStep):
    """Latches the object's stiffness class at incipient grasp, updated every
    config.progress_time s.

    Input ports:
        finger1_element_forces, finger2_element_forces (3 * num_elements): measured
            element forces, row-major (num_elements, 3), (F_x, F_y, F_z) in N.
        grasping (1): > 0.5 while the finger controller waits for a class (its
            `classify_request` output).
    Output ports (latched from the ClassifierState):
        stiffness_class (1): UNCLASSIFIED (-1) or index into STIFFNESS_CLASSES.
        velocity_ratio (1): re-push velocity ratio, 0 while unclassified.
    """

    def __init__(self, config=None, num_elements=41):
        self._config = config if config is not None else StiffnessConfig()
        super().__init__(self._config.progress_time, ClassifierState(), outputs={
            "stiffness_class": lambda s: [float(s.class_index)],
            "velocity_ratio": lambda s: [s.velocity_ratio]})
        self._force_ports = [
            self.DeclareVectorInputPort(name=f"finger{k}_element_forces",
                                        size=3 * num_elements)
            for k in (1, 2)]
        self._grasping_port = self.DeclareVectorInputPort(name="grasping", size=1)

        self._readers = {  # ClassifierInputs' fields: (ports, convert)
            "finger_normal_forces": (self._force_ports,
                                     lambda *f: [total_normal_force(x) for x in f]),
            "grasping": ((self._grasping_port,), lambda v: v[0] > 0.5)}

    def next_state(self, context, state):
        return update_classifier(state, self.recorded_inputs(context, self._readers),
                                 self._config)
