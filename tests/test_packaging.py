"""What a wheel carries: every folder of the library, the top-level models/ and sweeps/
mapped into the package, found through tactile_drake.package_data. (.ci/run builds the
wheel, installs it into a fresh venv and runs from it.)"""

import tomllib
from pathlib import Path

from tactile_drake.package_data import shipped_dir
from tactile_drake.station.model_package import MODELS_DIR, PACKAGE_XML
from tactile_drake.sweep.spec import SPECS_DIR

ROOT = Path(__file__).resolve().parent.parent
SETUPTOOLS = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]


def test_the_wheel_lists_every_folder_of_the_library_and_the_mapped_ones():
    library = {"tactile_drake"} | {
        "tactile_drake." + d.name for d in (ROOT / "tactile_drake").iterdir()
        if d.is_dir() and any(d.glob("*.py"))}
    mapped = set(SETUPTOOLS["package-dir"])
    assert mapped == {"tactile_drake.models", "tactile_drake.sweeps"}
    assert set(SETUPTOOLS["packages"]) == library | mapped
    for package, folder in SETUPTOOLS["package-dir"].items():
        assert (ROOT / folder).is_dir() and package in SETUPTOOLS["package-data"]


def test_a_checkout_finds_its_top_level_folders():
    assert shipped_dir("models") == MODELS_DIR == ROOT / "models"
    assert shipped_dir("sweeps") == SPECS_DIR == ROOT / "sweeps"
    assert PACKAGE_XML.is_file() and "tactile_drake" in PACKAGE_XML.read_text()
    assert sorted(p.stem for p in SPECS_DIR.glob("*.yaml"))


def test_the_readme_test_command_is_what_ci_runs():
    command = 'pip install -e ".[test]" && python -m pytest -q'
    assert command in (ROOT / "README.md").read_text()
    assert command.replace("pip install", "pip install -q") in (ROOT / ".ci/run").read_text()
