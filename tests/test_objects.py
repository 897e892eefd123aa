"""The object catalogue agrees with the committed SDFs (read here independently, as
text) and with the dimensions the station placed objects by before it was read."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from tactile_drake.station import objects
from tactile_drake.errors import ScenarioError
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
    assert spec.model_path.is_file() and spec.kind == "catalogue"
    assert (spec.mass_kg, spec.shape, spec.size) == sdf_facts(spec.model_path)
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


# ---------------------------------------------------------------------------------------
# Objects from outside the catalogue.

def scene(object_name, **fields):
    from tactile_drake.station.config import SceneConfig
    return SceneConfig(object=object_name, **fields)


ONE_LINK_SDF = """<?xml version="1.0"?>
<sdf version="1.9" xmlns:drake="http://drake.mit.edu">
  <model name="{model}">
    <link name="{link}">
      <inertial><mass>{mass}</mass>
        <inertia><ixx>1e-5</ixx><iyy>1e-5</iyy><izz>1e-5</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia>
      </inertial>
      <collision name="side">
        <geometry><cylinder><radius>0.0175</radius><length>0.06</length></cylinder></geometry>
        <drake:proximity_properties>{proximity}</drake:proximity_properties>
      </collision>
    </link>{extra}
  </model>
</sdf>
"""
COMPLIANT = ("<drake:compliant_hydroelastic/><drake:hydroelastic_modulus>1e7"
             "</drake:hydroelastic_modulus><drake:mesh_resolution_hint>0.01"
             "</drake:mesh_resolution_hint><drake:mu_static>0.6</drake:mu_static>")


def write_sdf(folder, name="cup.sdf", model="cup", link="shell", mass=0.06,
              proximity=COMPLIANT, extra=""):
    path = folder / name
    path.write_text(ONE_LINK_SDF.format(model=model, link=link, mass=mass,
                                        proximity=proximity, extra=extra))
    return path


@pytest.mark.parametrize("name, kind", [
    ("", "none"), ("wood_block", "catalogue"), ("box", "parametric"),
    ("cylinder", "parametric"), ("package://tactile_drake/objects/paper_box.sdf", "url"),
    ("my/cup.SDF", "file"), ("cup.urdf", "file")])
def test_object_kind_of_each_spelling(name, kind):
    assert objects.object_kind(name) == kind


def test_an_unknown_name_is_refused_naming_the_field_and_the_kinds():
    with pytest.raises(ScenarioError, match=r"'scene.object' must be a catalogue name "
                       r"\(.*paper_box.*\), box or cylinder .*\.sdf or \.urdf.*package://.*"
                       r"got 'teapot'"):
        objects.object_kind("teapot")


def test_parametric_box_and_cylinder_read_from_their_generated_models():
    box = objects.object_spec(scene("box", object_width_mm=30, object_height_mm=70,
                                    object_mass_kg=0.2, object_hydroelastic_modulus=2e5,
                                    object_friction=0.45))
    assert (box.kind, box.shape, box.url, box.model_path) == ("parametric", "box", "", None)
    assert box.size == pytest.approx((0.03, 0.03, 0.07)) and box.mass_kg == 0.2
    assert (box.base_depth, box.top_height) == pytest.approx((0.035, 0.035))
    assert (box.hydroelastic_modulus, box.field_depth) == pytest.approx((2e5, 0.015))
    cylinder = objects.object_spec(scene("cylinder", object_width_mm=50,
                                         object_height_mm=30))
    assert cylinder.shape == "cylinder" and cylinder.size == pytest.approx((0.025, 0.03))
    assert cylinder.field_depth == pytest.approx(0.015)  # its half length, < its radius
    assert "<drake:mu_static>0.45</drake:mu_static>" in box.model_text


@pytest.mark.parametrize("shape, inertia", [
    ("box", lambda m, w, h: (m * (w * w + h * h) / 12, m * w * w / 6)),
    ("cylinder", lambda m, w, h: (m * (3 * w * w / 4 + h * h) / 12, m * w * w / 8))])
def test_parametric_inertia_is_the_solid_shapes(shape, inertia):
    from pydrake.multibody.plant import MultibodyPlant
    m, w, h = 0.12, 0.045, 0.07
    spec = objects.object_spec(scene(shape, object_width_mm=w * 1e3,
                                     object_height_mm=h * 1e3, object_mass_kg=m))
    plant = MultibodyPlant(0.0)
    instance = objects.make_parser(plant).AddModelsFromString(spec.model_text, "sdf")[0]
    I = plant.GetBodyByName("body", instance).default_rotational_inertia().CopyToFullMatrix3()
    np.testing.assert_allclose(np.diag(I), [inertia(m, w, h)[0]] * 2 + [inertia(m, w, h)[1]],
                               rtol=1e-12)


def test_the_derived_class_is_the_catalogues_for_every_catalogue_object():
    for name in OBJECTS:
        spec = OBJECTS[name]
        assert objects.derived_stiffness(spec.hydroelastic_modulus,
                                         spec.field_depth) == spec.stiffness


@pytest.mark.parametrize("modulus, depth, expected", [
    (1.5e5, 0.02, "soft"), (2.39e5, 0.02, "soft"), (2.4e5, 0.02, ""), (4e6, 0.02, "hard"),
    (1.19e5, 0.01, "soft"), (1.99e6, 0.01, ""), (2e6, 0.01, "hard"), (2e7, 0.015, "hard"),
    (np.inf, 0.0, "hard")])
def test_derived_class_at_fixed_gradients(modulus, depth, expected):
    assert objects.derived_stiffness(modulus, depth) == expected


def test_expected_class_is_the_scene_field_when_given():
    assert objects.expected_stiffness(scene("paper_box")) == "soft"
    assert objects.expected_stiffness(scene("paper_box", object_stiffness="hard")) == "hard"
    assert objects.expected_stiffness(scene("box", object_hydroelastic_modulus=1.5e5)) \
        == "soft"
    assert objects.expected_stiffness(scene("")) == ""


def test_a_users_sdf_of_any_link_name(tmp_path):
    spec = objects.object_spec(scene(str(write_sdf(tmp_path))))
    assert (spec.kind, spec.body_name, spec.shape, spec.mass_kg) == (
        "file", "shell", "cylinder", 0.06)
    assert spec.url == (tmp_path / "cup.sdf").as_uri() and spec.stiffness == "hard"


def test_a_users_urdf(tmp_path):
    path = tmp_path / "can.urdf"
    path.write_text("""<?xml version="1.0"?>
<robot name="can" xmlns:drake="http://drake.mit.edu">
  <link name="can_link">
    <inertial><mass value="0.05"/>
      <inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><geometry><box size="0.03 0.03 0.05"/></geometry>
      <drake:proximity_properties><drake:compliant_hydroelastic/>
        <drake:hydroelastic_modulus value="1.5e5"/></drake:proximity_properties>
    </collision>
  </link>
</robot>
""")
    spec = objects.object_spec(scene(str(path)))
    assert (spec.body_name, spec.shape, spec.mass_kg, spec.stiffness) == (
        "can_link", "box", 0.05, "soft")
    text, fmt = objects.scaled_model(spec, 2.0)
    assert fmt == "urdf" and 'value="0.1"' in text and 'ixx="2e-05"' in text


def test_a_package_url_resolves_through_the_model_package():
    spec = objects.object_spec(scene("package://tactile_drake/objects/wood_block.sdf"))
    assert spec.kind == "url" and spec.model_path == OBJECTS["wood_block"].model_path
    assert (spec.mass_kg, spec.size, spec.stiffness) == (0.038, (0.04,) * 3, "hard")


@pytest.mark.parametrize("object_name, message", [
    ("package://no_such_package/cup.sdf", r"'scene.object' .*cannot resolve the URL"),
    ("package://tactile_drake/objects/sinusoid_object.obj", r"must name an .sdf or .urdf"),
    ("package://tactile_drake/scenes/arm_on_floor.dmd.yaml", r"must name an .sdf or .urdf")])
def test_bad_urls_are_refused_naming_the_field(object_name, message):
    with pytest.raises(ScenarioError, match=message):
        objects.object_spec(scene(object_name))


@pytest.mark.parametrize("kwargs, message", [
    ({"extra": '<link name="lid"><inertial><mass>0.01</mass></inertial></link>'},
     r"one body \(link\), has 2: shell, lid"),
    ({"extra": '<joint name="pin" type="fixed"><parent>world</parent>'
               '<child>shell</child></joint>'}, r"must be free .* by pin"),
    ({"mass": 0.0}, r"must have a positive mass, declares .0.0. kg"),
    ({"proximity": "<drake:mu_static>0.6</drake:mu_static>"},
     r"collision geometry 'side' must be hydroelastic"),
])
def test_a_users_model_is_checked_naming_the_field(tmp_path, kwargs, message):
    path = write_sdf(tmp_path, **kwargs)
    with pytest.raises(ScenarioError, match=rf"^'scene.object' \('{path}'\): .*{message}"):
        objects.object_spec(scene(str(path)))


def test_a_missing_or_broken_file_is_one_line_naming_the_field(tmp_path):
    with pytest.raises(ScenarioError, match=r"'scene.object' \(.*nothere.sdf'\): no such"):
        objects.object_spec(scene(str(tmp_path / "nothere.sdf")))
    (tmp_path / "bad.sdf").write_text("<sdf version='1.9'><model name='x'>")
    with pytest.raises(ScenarioError, match=r"cannot load the model") as error:
        objects.object_spec(scene(str(tmp_path / "bad.sdf")))
    assert "\n" not in str(error.value)


def test_an_edited_file_is_read_again(tmp_path):
    path = write_sdf(tmp_path, mass=0.06)
    assert objects.object_spec(scene(str(path))).mass_kg == 0.06
    import os
    write_sdf(tmp_path, mass=0.08)
    os.utime(path, ns=(0, path.stat().st_mtime_ns + 10**9))
    assert objects.object_spec(scene(str(path))).mass_kg == 0.08


def test_a_scaled_model_keeps_its_meshes_relative_to_its_file(tmp_path):
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "cup.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    mesh = "<visual name='v'><geometry><mesh><uri>meshes/cup.obj</uri></mesh></geometry></visual>"
    path = write_sdf(tmp_path, extra="")
    path.write_text(path.read_text().replace("<collision", mesh + "<collision"))
    text, fmt = objects.scaled_model(objects.object_spec(scene(str(path))), 0.5)
    assert fmt == "sdf" and f"<uri>{tmp_path / 'meshes' / 'cup.obj'}</uri>" in text
    assert "<mass>0.03</mass>" in text and "<ixx>5e-06</ixx>" in text


def test_the_catalogues_scaled_sdf_is_the_former_rewrite():
    """The text the station loaded a catalogue object from before (bit-identical runs)."""
    spec = OBJECTS["wood_block"]
    tree = ET.parse(spec.model_path)
    ET.register_namespace("drake", "http://drake.mit.edu")
    inertial = tree.find(".//link/inertial")
    for element in [inertial.find("mass"), *inertial.find("inertia")]:
        element.text = repr(float(element.text) * 1.7)
    assert objects.scaled_model(spec, 1.7) == (
        ET.tostring(tree.getroot(), encoding="unicode"), "sdf")


def test_a_model_without_a_mass_is_refused_not_taken_as_1_kg(tmp_path):
    path = write_sdf(tmp_path)
    path.write_text(path.read_text().replace("<mass>0.06</mass>", ""))
    with pytest.raises(ScenarioError, match=r"must declare a positive <mass>"):
        objects.object_spec(scene(str(path)))
