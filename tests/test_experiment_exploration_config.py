"""The exploration run's configuration: validation names the bad field."""

import pytest

from tactile_drake.experiments.exploration_config import ExplorationExperimentConfig


def test_experiment_config_validation():
    ExplorationExperimentConfig().validate()
    config = ExplorationExperimentConfig()
    config.controller.min_width = 0.010  # above the default profile's 3.7 mm
    with pytest.raises(ValueError, match="below the fingers' minimum width"):
        config.validate()
