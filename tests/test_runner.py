"""simulate_diagram (runner.py): a diverged simulation is one clear error naming the time
and the plant setting to change, not an internal error from SceneGraph."""

import numpy as np
import pytest
from pydrake.geometry import Sphere
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, CoulombFriction
from pydrake.multibody.tree import SpatialInertia
from pydrake.systems.framework import DiagramBuilder

from tactile_drake.app.cli import main
from tactile_drake.errors import SimulationDivergedError
from tactile_drake.experiments import transfer
from tactile_drake.experiments.runner import simulate_diagram


def _falling_ball():
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(builder, time_step=0.01)
    ball = plant.AddRigidBody("ball", SpatialInertia.SolidSphereWithMass(0.1, 0.01))
    # A collision geometry: the plant's step then asks SceneGraph for the ball's pose.
    plant.RegisterCollisionGeometry(ball, RigidTransform(), Sphere(0.01), "ball",
                                    CoulombFriction(0.5, 0.5))
    plant.Finalize()
    return builder.Build(), plant


def test_a_non_finite_state_is_a_clear_error_naming_the_time_step():
    diagram, plant = _falling_ball()
    scenario = transfer.default_scenario()
    scenario.duration_s = 0.1

    def thrown(context):  # what the contact solver's blow-up leaves: a NaN velocity
        state = plant.GetMyMutableContextFromRoot(context).get_mutable_discrete_state_vector()
        x = state.CopyToVector()
        x[plant.num_positions():] = np.nan  # SetVelocities refuses it
        state.SetFromVector(x)
    with pytest.raises(SimulationDivergedError, match=r"diverged at t = 0\.0\d\d s .*"
                       r"'plant_config\.time_step' \(this run's 0\.025 s"):
        simulate_diagram(diagram, scenario, thrown, progress=False)
    simulate_diagram(diagram, scenario, progress=False)  # finite: runs


def test_the_command_line_prints_it_as_an_error_not_a_bug(monkeypatch, tmp_path, capsys):
    def diverges(*args, **kwargs):
        raise SimulationDivergedError("the simulation diverged at t = 1.000 s (...)")
    monkeypatch.setattr("tactile_drake.experiments.grasp_loop.simulate_diagram", diverges)
    code = main(["run", "transfer", "--out", str(tmp_path / "run"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and "tactile-drake: error: the simulation diverged" in err, err
    assert not (tmp_path / "run").exists()  # no half-written run directory
