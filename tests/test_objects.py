"""The object catalogue agrees with the committed SDFs (read here independently, as
text) and with the dimensions the station placed objects by before it was read."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from tactile_drake.station import objects
from tactile_drake.station.objects import OBJECTS

# The hand-typed table the catalogue replaced: (base_depth, top_height, half_width).
FORMER_DIMENSIONS = {"paper_box": (0.020, 0.020, 0.020), "wood_block": (0.020, 0.020, 0.020),
                     "aluminium_block": (0.015, 0.015, 0.015),
                     "paper_cup": (0.030, 0.030, 0.020), "sinusoid_object": (0.0, 0.030, 0.015)}


def sdf_facts(path):
    """(mass, shape kind, size) from the SDF's text."""
    link = ET.parse(path).getroot().find("model/link")
    mass = float(link.find("inertial/mass").text)
    geometry = link.find("collision/geometry")
    box, cylinder = geometry.find("box"), geometry.find("cylinder")
    if box is not None:
        return mass, "box", tuple(float(v) for v in box.find("size").text.split())
    if cylinder is not None:
        return mass, "cylinder", (float(cylinder.find("radius").text),
                                  float(cylinder.find("length").text))
    return mass, "mesh", ()


def test_listing_names_parses_no_model(monkeypatch):
    catalogue = objects._Catalogue()
    monkeypatch.setattr(objects, "_read_models", lambda: pytest.fail("parsed"))
    assert "paper_box" in catalogue and "teapot" not in catalogue
    assert sorted(catalogue) == sorted(FORMER_DIMENSIONS)


@pytest.mark.parametrize("name", sorted(FORMER_DIMENSIONS))
def test_catalogue_agrees_with_the_committed_sdf(name):
    spec = OBJECTS[name]
    assert spec.sdf_path.is_file()
    assert (spec.mass_kg, spec.shape, spec.size) == sdf_facts(spec.sdf_path)
    # Exactly: the station places objects by these numbers (bit-identical runs).
    assert (spec.base_depth, spec.top_height, spec.half_width) == FORMER_DIMENSIONS[name]


def test_half_extents_of_box_and_cylinder():
    np.testing.assert_array_equal(OBJECTS["wood_block"].half_extents, [0.02] * 3)
    np.testing.assert_array_equal(OBJECTS["paper_cup"].half_extents, [0.02, 0.03])
    with pytest.raises(ValueError, match="sinusoid_object"):
        OBJECTS["sinusoid_object"].half_extents


def test_unknown_object_is_a_key_error():
    with pytest.raises(KeyError):
        OBJECTS["teapot"]


def test_the_catalogue_is_filled_once():
    first = OBJECTS["paper_cup"]
    assert OBJECTS["paper_cup"] is first
