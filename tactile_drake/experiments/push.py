"""The centre / edge push of seed 001 §III B (Figs. 7-8): the fingers hold a wood block
and an external force pushes it, through its centre (`push.where: center`; the element
displacements follow the force) or at its edge (`push.where: edge`; the block turns
slightly and the displacements follow its rotation).

The force comes from PushForce, a small system feeding the plant's applied spatial
force input; the hand starts open around the block at the grasping point, grasps it
(ended about 4 s in), lifts it 30 mm in 4.6 s and holds it (no release) before
the push at 10 s.
"""

import math

import numpy as np
from pydrake.common.value import Value
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.framework import LeafSystem

from tactile_drake.errors import ScenarioError
from tactile_drake.experiments.grasp_loop import run_grasp_diagram
from tactile_drake.experiments.runner import log_as_read, log_computed
from tactile_drake.experiments.scenario import carry_scenario, check_grasped_object
from tactile_drake.station.objects import object_spec
from tactile_drake.station.config import SceneConfig

NAME = "push"
PUSH_PERIOD = 0.01  # s, update of the applied force (the default plant step)
OBJECT_LOG_PERIOD = 0.025  # s, the object's logged state
ON_SURFACE_TOLERANCE_M = 1e-4


def default_scenario():
    return carry_scenario(duration_s=15.0, scene=SceneConfig(object="wood_block"))


def object_half_extents(scene):
    """The object's collision shape in its body frame O: ('box', (3,) half sizes) or
    ('cylinder', (radius, half length along z_O)), m, from its model."""
    spec = object_spec(scene)
    if spec.shape not in ("box", "cylinder"):
        raise ScenarioError(f"'scene.object': the push needs a box or cylinder object, "
                            f"'{scene.object}' is neither")
    return spec.shape, np.asarray(spec.half_extents, dtype=float)


def point_in_object(p_OQ, shape, half_extents, tolerance=ON_SURFACE_TOLERANCE_M):
    """True if the point p_OQ (m, in O) lies on or inside the object's shape."""
    p = np.asarray(p_OQ, dtype=float)
    if shape == "box":
        return bool(np.all(np.abs(p) <= half_extents + tolerance))
    radius, half_length = half_extents
    return bool(math.hypot(p[0], p[1]) <= radius + tolerance
                and abs(p[2]) <= half_length + tolerance)


def check_scenario(scenario):
    """Raise ScenarioError for settings that only the whole scenario shows wrong."""
    push, name = scenario.push, scenario.scene.object
    check_grasped_object(scenario, "push")
    if not push.end_s <= scenario.duration_s:
        raise ScenarioError(f"'push': the force ends at start_s + ramp_s + hold_s = "
                            f"{push.end_s} s, after the run (duration_s = "
                            f"{scenario.duration_s} s)")
    shape, half = object_half_extents(scenario.scene)
    if not point_in_object(np.asarray(push.point_O_mm) * 1e-3, shape, half):
        raise ScenarioError(f"'push.edge_point_O_mm': {push.edge_point_O_mm} mm is off "
                            f"the {name} ({shape}, half extents {np.round(half * 1e3, 1)} mm "
                            f"in its body frame)")


def push_magnitude(t, config):
    """The force's magnitude at time t (N): 0, a linear ramp over ramp_s, the applied
    magnitude for hold_s, then 0 (PushConfig)."""
    if t < config.start_s or t >= config.end_s:
        return 0.0
    if t < config.start_s + config.ramp_s:
        return config.applied_magnitude_N * (t - config.start_s) / config.ramp_s
    return config.applied_magnitude_N


class PushForce(LeafSystem):
    """The push on one body, updated every PUSH_PERIOD s.

    Args:
        body_index: the pushed body B.
        p_BQ: (3,) the application point Q in B (m).
        R_W_AG: RotationMatrix of AG in the world.
        config: PushConfig (direction in AG, magnitude and timing).
    Output ports (from state):
        spatial_forces: [ExternallyAppliedSpatialForce], for the plant's
            applied_spatial_force input.
        f_AG (3): the applied force in AG (N), for logs.
    """

    def __init__(self, body_index, p_BQ, R_W_AG, config):
        super().__init__()
        self._config = config
        direction = np.asarray(config.direction_AG, dtype=float)
        self._u_AG = direction / np.linalg.norm(direction)
        self._u_W = R_W_AG.multiply(self._u_AG)
        self._body_index = body_index
        self._p_BQ = np.asarray(p_BQ, dtype=float)
        self._forces_index = self.DeclareAbstractState(Value(self._spatial_forces(0.0)))
        self._f_AG_index = self.DeclareDiscreteState(3)
        self.DeclareStateOutputPort("spatial_forces", self._forces_index)
        self.DeclareStateOutputPort("f_AG", self._f_AG_index)
        self.DeclarePeriodicUnrestrictedUpdateEvent(period_sec=PUSH_PERIOD, offset_sec=0.0,
                                                    update=self._update)

    def _spatial_forces(self, magnitude):
        force = ExternallyAppliedSpatialForce()
        force.body_index = self._body_index
        force.p_BoBq_B = self._p_BQ
        force.F_Bq_W = SpatialForce(np.zeros(3), magnitude * self._u_W)
        return [force]

    def _update(self, context, state):
        magnitude = push_magnitude(context.get_time(), self._config)
        state.get_mutable_abstract_state(self._forces_index).set_value(
            self._spatial_forces(magnitude))
        state.get_mutable_discrete_state(self._f_AG_index).SetFromVector(
            magnitude * self._u_AG)


def add_pusher(builder, station, loggers, scenario):
    """Add the push force on the object and its loggers to the grasp loop's `builder`;
    returns the simulation events (none)."""
    plant = station.plant
    pusher = builder.AddNamedSystem("push", PushForce(
        station.object_body.index(), np.asarray(scenario.push.point_O_mm) * 1e-3,
        station.X_W_AG.rotation(), scenario.push))
    builder.Connect(pusher.GetOutputPort("spatial_forces"),
                    plant.get_applied_spatial_force_input_port())
    loggers["push.f_AG"] = log_computed(builder, pusher.GetOutputPort("f_AG"), PUSH_PERIOD)
    loggers["plant.object_state"] = log_as_read(
        builder, plant.get_state_output_port(station.object_instance), OBJECT_LOG_PERIOD)
    return ()


def simulate(scenario, meshcat=None, progress=True):
    """Simulate the hold and the push. Returns (signals, RunTiming)."""
    return run_grasp_diagram(NAME, scenario, meshcat, progress,
                             lambda builder, station, loggers: add_pusher(
                                 builder, station, loggers, scenario))
