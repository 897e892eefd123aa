"""Where the models live: the `tactile_drake` package of SDFs and scenes, and a Parser
that resolves its `package://tactile_drake/...` URLs (for the station, the object
catalogue and any analysis that rebuilds a model), Drake's own, and those of the
packages on ROS_PACKAGE_PATH (a user's objects)."""

from pydrake.multibody.parsing import Parser

from tactile_drake.package_data import shipped_dir

MODELS_DIR = shipped_dir("models")
PACKAGE_XML = MODELS_DIR / "package.xml"


def make_parser(plant):
    parser = Parser(plant)
    if not PACKAGE_XML.is_file():
        raise FileNotFoundError(f"model package file '{PACKAGE_XML}' is missing")
    parser.package_map().AddPackageXml(str(PACKAGE_XML))
    parser.package_map().PopulateFromRosPackagePath()
    return parser
