"""The folders shipped with the package: `models/` (the `tactile_drake` model package)
and `sweeps/` (the shipped sweep specs). They sit at the project's top level; a wheel
carries them inside the package (pyproject.toml maps them as `tactile_drake.models` and
`tactile_drake.sweeps`), so an installed package finds them through importlib.resources
and a source checkout (editable install or PYTHONPATH) beside the package."""

from importlib import resources
from pathlib import Path


def shipped_dir(name):
    """The shipped folder `name` ('models' or 'sweeps'): inside the installed package,
    else at the top level of the checkout the package is imported from."""
    package = Path(str(resources.files("tactile_drake")))
    inside = package / name
    return inside if inside.is_dir() else package.parent / name
