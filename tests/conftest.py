import pytest
from pydrake.multibody.parsing import AddDirectives, ModelDirective

from tactile_drake.scenario import Scenario, SceneConfig


def press_rig_scenario(object_name="wood_block", tilt_deg=0.0, time_step=0.005):
    """A scenario of one dome on the force-driven press rig over `object_name`."""
    scenario = Scenario(
        directives=[ModelDirective(add_directives=AddDirectives(
            file="package://tactile_drake/scenes/press_rig.dmd.yaml"))],
        scene=SceneConfig(object=object_name, press_tilt_deg=tilt_deg))
    scenario.plant_config.time_step = time_step
    return scenario


@pytest.fixture
def rig_scenario():
    return press_rig_scenario
