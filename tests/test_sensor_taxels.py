"""TaxelVisualizer alone (FixValue'd forces and pose): the elements and arrows in Meshcat,
and the arrows' length, pose and visibility in a Meshcat recording."""

import base64
import re
import struct

import numpy as np
import pytest
from pydrake.geometry import FrameId, FramePoseVector, Meshcat
from pydrake.math import RigidTransform
from pydrake.systems.analysis import Simulator

from tactile_drake.sensor import DomeLayout, TaxelVisualizer
from tactile_drake.sensor.dome import element_forces_S

PATH = "/drake/tactile/test"


@pytest.fixture(scope="module")
def meshcat():
    return Meshcat()


def _run(meshcat, forces_E, record=False):
    layout = DomeLayout()
    frame = FrameId.get_new_id()
    visualizer = TaxelVisualizer(meshcat, layout, frame, RigidTransform(), 0.1, PATH)
    simulator = Simulator(visualizer)
    context = simulator.get_mutable_context()
    visualizer.get_input_port(0).FixValue(context, np.ravel(forces_E))
    poses = FramePoseVector()
    poses.set_value(frame, RigidTransform([0.1, 0.0, 0.2]))
    visualizer.get_input_port(1).FixValue(context, poses)
    if record:
        meshcat.StartRecording()
    simulator.AdvanceTo(0.26)  # the publishes at 0.05, 0.15, 0.25
    if record:
        meshcat.StopRecording()
        meshcat.PublishRecording()
    return visualizer


def test_contract_and_the_scene_it_draws(meshcat):
    forces = np.zeros((41, 3))
    forces[0] = (0.0, 0.0, 1.0)
    visualizer = _run(meshcat, forces)
    assert visualizer.num_input_ports() == 2 and visualizer.get_input_port(0).size() == 123
    for i in (0, 40):
        assert meshcat.HasPath(f"{PATH}/element_{i}")
        assert meshcat.HasPath(f"{PATH}/force_{i}/shaft")
    assert not meshcat.HasPath(f"{PATH}/element_41")


def _commands(html):
    """The decoded bytes of every command embedded in a Meshcat StaticHtml page."""
    return [base64.b64decode(blob) for blob in
            re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", html)]


def test_the_recording_carries_the_arrows(meshcat):
    forces = np.zeros((41, 3))
    forces[3] = (0.1, 0.0, 0.5)
    _run(meshcat, forces, record=True)
    animation = [c for c in _commands(meshcat.StaticHtml()) if b"set_animation" in c]
    assert len(animation) == 1
    for track in (f"{PATH}/force_3".encode(), b".scale", b".visible", b".quaternion"):
        assert track in animation[0], track
    # The arrow's length (0.01 m/N) as the msgpack double of its scale's z.
    length = np.linalg.norm(element_forces_S(DomeLayout(), forces)[3]) * 0.01
    assert length == pytest.approx(0.0051, rel=0.02)
    assert b"\xcb" + struct.pack(">d", length) in animation[0]
    meshcat.DeleteRecording()
