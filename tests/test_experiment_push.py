"""The centre / edge push (seed 001 Figs. 7-8): the force system's contract, the
direction and rotation metrics on synthetic displacement fields, bad settings, and both
pushes end to end."""

import json

import numpy as np
import pytest
from pydrake.math import RotationMatrix
from pydrake.multibody.tree import BodyIndex
from pydrake.systems.analysis import Simulator

from tactile_drake.analysis.push_metrics import (direction_deviations_deg,
                                                 rotational_coherence, tangential_cosines)
from tactile_drake.app.cli import main
from tactile_drake.experiments import push
from tactile_drake.experiments.configs import PushConfig
from tactile_drake.station.config import SceneConfig


def test_magnitude_ramps_holds_and_stops():
    config = PushConfig(start_s=10.0, ramp_s=1.0, hold_s=3.0, magnitude_N=0.4)
    values = [push.push_magnitude(t, config) for t in (9.99, 10.0, 10.5, 11.0, 13.99, 14.0)]
    assert values == pytest.approx([0.0, 0.0, 0.2, 0.4, 0.4, 0.0])
    step = PushConfig(where="edge", start_s=1.0, ramp_s=0.0, hold_s=1.0,
                      edge_magnitude_N=0.15)
    assert push.push_magnitude(1.0, step) == 0.15


def test_push_force_system_contract_and_output():
    config = PushConfig(start_s=0.0, ramp_s=0.0, hold_s=1.0, direction_AG=[0.0, 0.0, 2.0])
    R_W_AG = RotationMatrix.MakeXRotation(np.pi / 2)
    system = push.PushForce(BodyIndex(3), [0.0, 0.0, 0.02], R_W_AG, config)
    assert system.num_input_ports() == 0 and system.num_output_ports() == 2
    simulator = Simulator(system)
    simulator.AdvanceTo(0.015)  # the updates at 0 and 10 ms
    context = simulator.get_context()
    (force,) = system.GetOutputPort("spatial_forces").Eval(context)
    assert int(force.body_index) == 3
    np.testing.assert_allclose(force.p_BoBq_B, [0.0, 0.0, 0.02])
    np.testing.assert_allclose(force.F_Bq_W.translational(), [0.0, -0.4, 0.0], atol=1e-12)
    np.testing.assert_allclose(system.GetOutputPort("f_AG").Eval(context), [0, 0, 0.4])


def test_application_point_on_or_in_the_object():
    shape, half = push.object_half_extents(SceneConfig(object="wood_block"))
    assert shape == "box" and half == pytest.approx([0.02] * 3)
    assert push.point_in_object([0.0, 0.0, 0.02], shape, half)
    assert not push.point_in_object([0.0, 0.0, 0.021], shape, half)
    shape, half = push.object_half_extents(SceneConfig(object="paper_cup"))
    assert shape == "cylinder" and half == pytest.approx([0.02, 0.03])
    assert not push.point_in_object([0.015, 0.015, 0.0], shape, half)


@pytest.mark.parametrize("overrides, message", [
    (["push.where=top"], "'push.where' must be one of 'center', 'edge'"),
    (["push.where=edge", "push.edge_point_O_mm=[0, 0, 25]"], "is off the wood_block"),
    (["push.magnitude_N=-1"], "'push.magnitude_N' must be a number within (0, 10] N"),
    (["push.direction_AG=[0, 0, 0]"], "direction_AG must not be zero"),
    (["push.hold_s=10"], "after the run"),
])
def test_bad_settings_fail_before_simulating(tmp_path, capsys, overrides, message):
    argv = ["run", "push", "--out", str(tmp_path / "r"), "--quiet"]
    assert main(argv + sum((["--set", o] for o in overrides), [])) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "r").exists()


def _patch():
    """A flat patch in the plane x = 0 (normal +x): a centre element and a ring of 8."""
    angles = np.arange(8) * np.pi / 4
    p = np.column_stack([np.zeros(9), np.r_[0, 3e-3 * np.cos(angles)],
                         np.r_[0, 3e-3 * np.sin(angles)]])
    n = np.tile([1.0, 0.0, 0.0], (9, 1))
    return p, n, np.ones(9)


def test_translation_follows_the_force_projected_into_the_tangent_planes():
    p, n, F_z = _patch()
    delta = np.tile([0.0, 0.0, 5e-6], (9, 1))
    # A force leaning into the patch: its normal part is dropped by the projection.
    deviations = direction_deviations_deg(delta, n, np.array([0.6, 0.0, 0.8]))
    assert deviations == pytest.approx(np.zeros(9), abs=1e-6)
    assert direction_deviations_deg(delta[:1], n[:1], np.array([0.0, 1.0, 0.0])) \
        == pytest.approx([90.0])
    cos, eligible = tangential_cosines(delta, n, p, F_z, np.array([1.0, 0.0, 0.0]))
    assert eligible.tolist() == [False] + [True] * 8
    assert rotational_coherence(cos[eligible]) < 0.5


def test_rotation_about_the_patch_centre_is_coherent_about_a_common_axis():
    p, n, F_z = _patch()
    delta = np.cross([1e-3, 0.0, 0.0], p)  # turning about +x through the centre
    cos, eligible = tangential_cosines(delta, n, p, F_z, np.array([1.0, 0.0, 0.0]))
    assert cos[eligible] == pytest.approx(np.ones(8))
    # The other finger's dome faces the other way: same turn, same sense about +x.
    cos2, _ = tangential_cosines(delta, -n, p, F_z, np.array([1.0, 0.0, 0.0]))
    assert cos2[eligible] == pytest.approx(np.ones(8))
    assert rotational_coherence(np.r_[cos[eligible], -0.9, 0.1]) == pytest.approx(0.8)


@pytest.fixture(scope="module", params=["center", "edge"])
def push_run(request, tmp_path_factory):
    out = tmp_path_factory.mktemp("push") / request.param
    assert main(["run", "push", "--out", str(out), "--quiet",
                 "--set", f"push.where={request.param}"]) == 0
    return request.param, json.loads((out / "metrics.json").read_text()), out


def test_push_displacements_follow_the_force_or_the_rotation(push_run):
    where, metrics, out = push_run
    assert metrics["where"] == where and metrics["n_loaded_elements"] >= 6
    if where == "center":
        assert metrics["mean_direction_deviation_deg"] <= 15.0
        assert metrics["object_rotation_deg"] < 1.0
    else:
        assert metrics["rotational_coherence"] >= 0.8
        assert metrics["object_rotation_deg"] > 1.0
    assert (out / "figures" / "element_displacements.png").stat().st_size > 0
