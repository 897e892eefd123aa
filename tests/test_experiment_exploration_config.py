"""The exploration run's configuration: validation names the bad field."""

import pytest

from tactile_drake.experiments.exploration_config import ExplorationExperimentConfig


def test_experiment_config_validation():
    ExplorationExperimentConfig().validate()
    config = ExplorationExperimentConfig()
    config.object.min_width = 0.009
    with pytest.raises(ValueError, match="below the fingers' minimum width"):
        config.validate()
