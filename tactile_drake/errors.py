"""The project's own exceptions: the bottom layer, importing nothing of the project, so
every layer can raise them and the command line can turn each into one clear message."""

import math


class ScenarioError(ValueError):
    """A scenario field or file is invalid; the message names it and what is valid."""


class UnknownExperimentError(ScenarioError):
    """No experiment of that name is registered; the message lists the valid names."""


class SensorSetupError(ValueError):
    """A tactile sensor cannot be built as asked (its dome geometry, sensor frame,
    calibration or the plant's contact model); the message names what and what is
    expected."""


class RunDirectoryError(ValueError):
    """A run directory (or a file written beside it) cannot be written or read; the
    message names the path."""


class SimulationDivergedError(RuntimeError):
    """The simulated state became non-finite (the contact solver threw a body); the
    message names the time and the plant setting to change."""


class RunDataError(RunDirectoryError):
    """A run directory cannot be read as asked; the message names the file or signal."""


def require(condition, field, message):
    """Raise ScenarioError "'field' message" unless `condition`."""
    if not condition:
        raise ScenarioError(f"'{field}' {message}")


def require_positive(value, field):
    require(isinstance(value, (int, float)) and math.isfinite(value) and value > 0,
            field, f"must be a positive number, got {value}")
