"""The objects a scene can hold, and the one place their model facts are read.

`scene.object` names one of four kinds:
- a catalogue name (`OBJECTS`: the experiments' objects under models/objects/);
- a path to a user's `.sdf` or `.urdf` file (relative to the current directory);
- a `package://` (or `file://`) URL the parser resolves;
- `box` or `cylinder`: a parametric object built in memory from the scene's
  `object_width_mm`, `object_height_mm`, `object_mass_kg`, `object_hydroelastic_modulus`,
  `object_friction` and `object_hunt_crossley_dissipation` (an SDF text, loaded with
  `Parser.AddModelsFromString`).

What a model says (mass, collision shape and extent, hydroelastic modulus) is read from
the model itself, through Drake's Parser and the scene graph's inspector, once per
process and model and only when first asked for; what no model says (welded or free,
the papers' stiffness class) is the catalogue's table, or for any other object the class
derived from its modulus (`derived_stiffness`). Listing or testing catalogue names does
not parse anything.

A model stands as written: its z_O is up, and it rests on the lowest point of its
collision geometry.
"""

import collections.abc
import dataclasses as dc
import functools
import itertools
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
from pydrake.geometry import (Box, Capsule, Convex, Cylinder, Ellipsoid, Mesh, SceneGraph,
                              Sphere)
from pydrake.multibody.plant import MultibodyPlant

from tactile_drake.errors import ScenarioError
from tactile_drake.station.model_package import MODELS_DIR, make_parser

# name -> (welded to the world instead of resting free, the class the papers give it).
_ROLES = {
    "paper_box": (False, "soft"),
    "wood_block": (False, "hard"),
    "aluminium_block": (False, "hard"),
    "paper_cup": (False, "soft"),
    # Its mesh is generated from the profile (sinusoid_profile.py); base at z_O = 0.
    "sinusoid_object": (True, "hard"),
}
PARAMETRIC_SHAPES = ("box", "cylinder")
MODEL_SUFFIXES = (".sdf", ".urdf")
URL_SCHEMES = ("package://", "file://")

# The stiffness class of a model from its pressure field. The classifier sees Delta F,
# the normal-force increment over 0.1 s of closing at 2 mm/s just after contact, and
# calls < 0.08 N soft. Delta F grows with the object's pressure gradient E / depth
# (Drake's field rises linearly from 0 on the surface to E at `field_depth`, e.g. a
# box's smallest half size) in series with the dome's (1 MPa over its 10 mm radius,
# 1e8 Pa/m), and less on a curved face. Measured on parametric boxes and cylinders
# 20-55 mm wide (default sensor and classifier): at 7.5e6 Pa/m (the catalogue's paper
# objects, 1.5e5 Pa over 20 mm) Delta F = 0.039-0.050 N; at 1.5e7-2.5e7 0.046-0.087 N,
# either side of 0.08 by the sample's phase; box faces >= 0.136 N from 1e8 Pa/m, but a
# 20 mm cylinder's side 0.068 N at 1e8, 0.090 at 2e8 and 0.10 at 4e8; the catalogue's
# hard blocks (5e8-1.3e9 Pa/m) 0.12-0.18 N. Between the two gradients below neither
# class is wrong.
SOFT_BELOW_GRADIENT = 1.2e7  # Pa/m
HARD_FROM_GRADIENT = 2.0e8  # Pa/m


@dc.dataclass(frozen=True)
class ObjectSpec:
    """One object: its model's facts (SI, in its body frame O) and its role.

    kind: 'catalogue', 'file', 'url' or 'parametric'. url: what the parser loads
    ('' for a parametric object, whose SDF is `model_text`); model_path: the model file
    on disk (None for a parametric object). body_name: its one body's name.
    hydroelastic_modulus: Pa, the smallest of its collision geometries' (inf: rigid);
    field_depth: m, the depth at which that geometry's pressure field reaches it;
    friction: the smallest static Coulomb coefficient of its collision geometries (Drake
    combines it with the fingertips' as 2 mu1 mu2 / (mu1 + mu2); inf when unset).
    """
    name: str
    url: str
    mass_kg: float
    shape: str  # the collision geometry's kind: 'box', 'cylinder', ... or 'compound'
    size: tuple  # box: edge lengths (x, y, z); cylinder: (radius, length); else ()
    p_O_min: tuple  # the collision geometries' bounding box in O (m)
    p_O_max: tuple
    welded: bool = False
    stiffness: str = ""  # 'soft', 'hard', or '' (either counts)
    kind: str = "catalogue"
    body_name: str = "body"
    model_path: Path = None
    model_text: str = ""
    hydroelastic_modulus: float = math.inf
    field_depth: float = 0.0
    friction: float = math.inf

    @property
    def base_depth(self):
        """m, from its base up to its body frame origin."""
        return 0.0 - self.p_O_min[2]

    @property
    def top_height(self):
        """m, from its body frame origin up to its top face."""
        return self.p_O_max[2]

    @property
    def half_width(self):
        """m, half its size across y_O: the fingers' closing direction for the sinusoid,
        and for the graspable objects (square or round in x_O, y_O) any horizontal one."""
        return self.p_O_max[1]

    @property
    def half_extents(self):
        """box: (3,) half edge lengths; cylinder: (radius, half length along z_O)."""
        if self.shape == "box":
            return np.array(self.size) / 2
        if self.shape == "cylinder":
            return np.array([self.size[0], self.size[1] / 2])
        raise ValueError(f"object '{self.name}': a {self.shape} has no half extents")


def derived_stiffness(hydroelastic_modulus, field_depth):
    """'soft', 'hard', or '' (either counts): the class a model's pressure gradient
    E / depth calls for (see SOFT_BELOW_GRADIENT); a rigid model is hard."""
    if math.isinf(hydroelastic_modulus) or field_depth <= 0:
        return "hard"
    gradient = hydroelastic_modulus / field_depth
    if gradient < SOFT_BELOW_GRADIENT:
        return "soft"
    return "hard" if gradient >= HARD_FROM_GRADIENT else ""


def _url(name):
    return f"package://tactile_drake/objects/{name}.sdf"


def _shape_facts(shape):
    """(kind, size, local bounding box corners (lo, hi), field depth) of a collision
    shape; the depth is where Drake's compliant pressure field of it reaches E."""
    if isinstance(shape, Box):
        size = (shape.width(), shape.depth(), shape.height())
        half = np.array(size) / 2
        return "box", size, -half, half, float(half.min())
    if isinstance(shape, Cylinder):
        r, length = shape.radius(), shape.length()
        half = np.array([r, r, length / 2])
        return "cylinder", (r, length), -half, half, min(r, length / 2)
    if isinstance(shape, Sphere):
        half = np.full(3, shape.radius())
        return "sphere", (shape.radius(),), -half, half, shape.radius()
    if isinstance(shape, Capsule):
        r = shape.radius()
        half = np.array([r, r, r + shape.length() / 2])
        return "capsule", (r, shape.length()), -half, half, r
    if isinstance(shape, Ellipsoid):
        half = np.array([shape.a(), shape.b(), shape.c()])
        return "ellipsoid", tuple(half.tolist()), -half, half, float(half.min())
    if isinstance(shape, (Mesh, Convex)):
        hull = shape.GetConvexHull()
        V = np.array([hull.vertex(i) for i in range(hull.num_vertices())])
        lo, hi = V.min(axis=0), V.max(axis=0)
        return "mesh", (), lo, hi, float((hi - lo).min() / 2)
    raise ValueError(f"unsupported collision shape {type(shape).__name__}")


def _hydroelastic_modulus(props):
    """Pa of a collision geometry's hydroelastic properties: inf when rigid, None when
    it has none (point contact only)."""
    if props is None or not props.HasProperty("hydroelastic", "compliance_type"):
        return None
    if props.HasProperty("hydroelastic", "hydroelastic_modulus"):
        return float(props.GetProperty("hydroelastic", "hydroelastic_modulus"))
    return math.inf


def _static_friction(props):
    """The static Coulomb coefficient of a geometry's contact material (inf: unset)."""
    if props is None or not props.HasProperty("material", "coulomb_friction"):
        return math.inf
    return float(props.GetProperty("material", "coulomb_friction").static_friction())


def _model_facts(plant, scene_graph, instance, where):
    """(body name, mass, shape kind, size, p_O_min, p_O_max, modulus, field depth,
    friction) of the one free body of a parsed model instance; ScenarioError naming `where` when the
    model is not one free body with hydroelastic collision geometry and positive mass."""
    bodies = [plant.get_body(i) for i in plant.GetBodyIndices(instance)]
    if len(bodies) != 1:
        raise ScenarioError(f"{where}: the model must have one body (link), has "
                            f"{len(bodies)}: {', '.join(b.name() for b in bodies)}")
    body = bodies[0]
    joints = [plant.get_joint(i).name() for i in plant.GetJointIndices(instance)]
    if joints:
        raise ScenarioError(f"{where}: body '{body.name()}' must be free (rest on the "
                            f"floor), but the model joins it by {', '.join(joints)}")
    if not body.default_mass() > 0:
        raise ScenarioError(f"{where}: body '{body.name()}' must have a positive mass, "
                            f"has {body.default_mass()} kg")
    inspector = scene_graph.model_inspector()
    geometries = plant.GetCollisionGeometriesForBody(body)
    if not geometries:
        raise ScenarioError(f"{where}: body '{body.name()}' has no collision geometry")
    corners, fields, kinds, frictions = [], [], [], []
    for gid in geometries:
        name = inspector.GetName(gid).split("::")[-1]
        frictions.append(_static_friction(inspector.GetProximityProperties(gid)))
        modulus = _hydroelastic_modulus(inspector.GetProximityProperties(gid))
        if modulus is None:
            raise ScenarioError(
                f"{where}: collision geometry '{name}' must be hydroelastic (the sensor "
                "reads pressure fields; add <drake:compliant_hydroelastic/> and "
                "<drake:hydroelastic_modulus> to its <drake:proximity_properties>)")
        try:
            kind, size, lo, hi, depth = _shape_facts(inspector.GetShape(gid))
        except ValueError as e:
            raise ScenarioError(f"{where}: collision geometry '{name}': {e}") from None
        X_OG = inspector.GetPoseInFrame(gid)
        corners += [X_OG @ np.array(c) for c in itertools.product(*zip(lo, hi))]
        fields.append((modulus, depth))
        kinds.append((kind, tuple(float(v) for v in size)))
    corners = np.array(corners)
    kind, size = kinds[0] if len(kinds) == 1 else ("compound", ())
    modulus, depth = min(fields, key=lambda f: f[0] / f[1] if f[1] > 0 else math.inf)
    return (body.name(), body.default_mass(), kind, size,
            tuple(corners.min(axis=0).tolist()), tuple(corners.max(axis=0).tolist()),
            modulus, depth, min(frictions))


def _scratch_plant():
    plant = MultibodyPlant(0.0)
    scene_graph = SceneGraph()
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    return plant, scene_graph, make_parser(plant)


def _read_models():
    """Every catalogued object's spec, from its SDF parsed into one plant."""
    plant, scene_graph, parser = _scratch_plant()
    specs = {}
    for name, (welded, stiffness) in _ROLES.items():
        instance = parser.AddModels(url=_url(name))[0]
        body_name, mass, kind, size, lo, hi, modulus, depth, friction = _model_facts(
            plant, scene_graph, instance, f"object catalogue: '{name}'")
        specs[name] = ObjectSpec(name=name, url=_url(name), mass_kg=mass, shape=kind,
                                 size=size, p_O_min=lo, p_O_max=hi, welded=welded,
                                 stiffness=stiffness, body_name=body_name,
                                 model_path=MODELS_DIR / "objects" / f"{name}.sdf",
                                 hydroelastic_modulus=modulus, field_depth=depth,
                                 friction=friction)
    return specs


class _Catalogue(collections.abc.Mapping):
    """name -> ObjectSpec, read from the models on the first lookup of a spec."""

    def __init__(self):
        self._specs = None

    def __getitem__(self, name):
        if name not in _ROLES:
            raise KeyError(name)
        if self._specs is None:
            self._specs = _read_models()
        return self._specs[name]

    def __contains__(self, name):
        return name in _ROLES

    def __iter__(self):
        return iter(_ROLES)

    def __len__(self):
        return len(_ROLES)


OBJECTS = _Catalogue()


# ---------------------------------------------------------------------------------------
# Any object a scene names.

def object_kind(name):
    """'none', 'catalogue', 'parametric', 'url' or 'file' for a `scene.object` value;
    ScenarioError naming the field for anything else."""
    if name == "":
        return "none"
    if name in OBJECTS:
        return "catalogue"
    if name in PARAMETRIC_SHAPES:
        return "parametric"
    if name.startswith(URL_SCHEMES):
        return "url"
    if Path(name).suffix.lower() in MODEL_SUFFIXES:
        return "file"
    raise ScenarioError(
        f"'scene.object' must be a catalogue name ({', '.join(sorted(OBJECTS))}), "
        f"{' or '.join(PARAMETRIC_SHAPES)} (built from scene.object_width_mm, ...), a "
        f"path to an .sdf or .urdf file, a package:// URL, or '' for none; got '{name}'")


def parametric_sdf(shape, width_mm, height_mm, mass_kg, hydroelastic_modulus, friction,
                   hunt_crossley_dissipation):
    """The SDF text of an upright box (width x width x height, edges along O's axes) or
    cylinder (diameter width, axis z_O), body frame at its centre, uniform density."""
    w, h, m = width_mm * 1e-3, height_mm * 1e-3, mass_kg
    if shape == "box":
        geometry = f"<box><size>{w!r} {w!r} {h!r}</size></box>"
        ixx, izz = m * (w * w + h * h) / 12, m * w * w / 6
        hint = min(w, h) / 2  # a box's mesh is its own; the hint is not used
    else:
        r = w / 2
        geometry = f"<cylinder><radius>{r!r}</radius><length>{h!r}</length></cylinder>"
        ixx, izz = m * (3 * r * r + h * h) / 12, m * r * r / 2
        hint = r / 2  # about 12 facets round
    return f"""<?xml version="1.0"?>
<sdf version="1.9" xmlns:drake="http://drake.mit.edu">
  <model name="{shape}">
    <link name="body">
      <inertial>
        <mass>{m!r}</mass>
        <inertia><ixx>{ixx!r}</ixx><iyy>{ixx!r}</iyy><izz>{izz!r}</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia>
      </inertial>
      <visual name="visual">
        <geometry>{geometry}</geometry>
        <material><diffuse>0.55 0.7 0.85 1</diffuse></material>
      </visual>
      <collision name="collision">
        <geometry>{geometry}</geometry>
        <drake:proximity_properties>
          <drake:compliant_hydroelastic/>
          <drake:hydroelastic_modulus>{hydroelastic_modulus!r}</drake:hydroelastic_modulus>
          <drake:mesh_resolution_hint>{hint!r}</drake:mesh_resolution_hint>
          <drake:hunt_crossley_dissipation>{hunt_crossley_dissipation!r}</drake:hunt_crossley_dissipation>
          <drake:mu_dynamic>{friction!r}</drake:mu_dynamic>
          <drake:mu_static>{friction!r}</drake:mu_static>
        </drake:proximity_properties>
      </collision>
    </link>
  </model>
</sdf>
"""


def _parsed_spec(name, kind, where, load, url="", model_path=None, model_text=""):
    """An ObjectSpec of a model `load(parser)` adds to a scratch plant."""
    plant, scene_graph, parser = _scratch_plant()
    try:
        instances = load(parser)
    except RuntimeError as e:  # Drake's parser: a missing file, bad XML, an unknown URL
        raise ScenarioError(f"{where}: cannot load the model: "
                            f"{' '.join(str(e).split())}") from None
    if len(instances) != 1:
        raise ScenarioError(f"{where}: the file must hold one model, holds "
                            f"{len(instances)}")
    body_name, mass, shape, size, lo, hi, modulus, depth, friction = _model_facts(
        plant, scene_graph, instances[0], where)
    if model_path is not None:
        _check_declared_mass(model_path, where)
    return ObjectSpec(name=name, url=url, mass_kg=mass, shape=shape, size=size,
                      p_O_min=lo, p_O_max=hi, welded=False,
                      stiffness=derived_stiffness(modulus, depth), kind=kind,
                      body_name=body_name, model_path=model_path, model_text=model_text,
                      hydroelastic_modulus=modulus, field_depth=depth, friction=friction)


def _check_declared_mass(path, where):
    """A model file must state its link's mass: Drake's parser reads a missing SDF
    <inertial> as 1 kg and a non-positive SDF mass as 1 kg too (with a warning)."""
    element = ET.parse(path).getroot().find(".//link/inertial/mass")
    if element is None:
        raise ScenarioError(f"{where}: its link must declare a positive <mass> in "
                            "<inertial> (without one Drake assumes 1 kg)")
    text = element.text if path.suffix.lower() == ".sdf" else element.get("value")
    try:
        mass = float(text)
    except (TypeError, ValueError):
        mass = math.nan
    if not mass > 0:
        raise ScenarioError(f"{where}: its link must have a positive mass, declares "
                            f"{(text or '').strip()!r} kg")


@functools.lru_cache(maxsize=64)
def _file_spec(path, mtime_ns, size):
    where = f"'scene.object' ('{path}')"
    if Path(path).is_dir() or not Path(path).is_file():
        raise ScenarioError(f"{where}: no such file")
    return _parsed_spec(str(path), "file", where,
                        lambda parser: parser.AddModels(file_name=str(path)),
                        url=Path(path).as_uri(), model_path=Path(path))


@functools.lru_cache(maxsize=64)
def _url_spec(url):
    where = f"'scene.object' ('{url}')"
    plant, _, parser = _scratch_plant()
    try:
        path = Path(parser.package_map().ResolveUrl(url))
    except RuntimeError as e:
        raise ScenarioError(f"{where}: cannot resolve the URL: "
                            f"{' '.join(str(e).split())}") from None
    if path.suffix.lower() not in MODEL_SUFFIXES:
        raise ScenarioError(f"{where}: must name an .sdf or .urdf file")
    return _parsed_spec(url, "url", where, lambda parser: parser.AddModels(url=url),
                        url=url, model_path=path)


@functools.lru_cache(maxsize=256)
def _parametric_spec(shape, *fields):
    text = parametric_sdf(shape, *fields)
    return _parsed_spec(shape, "parametric", f"'scene.object' ({shape})",
                        lambda parser: parser.AddModelsFromString(text, "sdf"),
                        model_text=text)


def combined_friction(mu1, mu2):
    """Drake's combined Coulomb coefficient of a contact pair, 2 mu1 mu2 / (mu1 + mu2)."""
    if math.isinf(mu1) or math.isinf(mu2):
        return min(mu1, mu2)
    return 2 * mu1 * mu2 / (mu1 + mu2)


def resolve_path(name):
    """The absolute path of a `scene.object` that names a file (relative to the current
    directory), else `name` unchanged."""
    if object_kind(name) != "file":
        return name
    return str(Path(name).expanduser().resolve())


def object_spec(scene):
    """The ObjectSpec of a SceneConfig's object (None for ''); ScenarioError naming the
    field when it cannot be read, or is not one free body with hydroelastic collision
    geometry and positive mass."""
    kind = object_kind(scene.object)
    if kind == "none":
        return None
    if kind == "catalogue":
        return OBJECTS[scene.object]
    if kind == "parametric":
        return _parametric_spec(scene.object, float(scene.object_width_mm),
                                float(scene.object_height_mm), float(scene.object_mass_kg),
                                float(scene.object_hydroelastic_modulus),
                                float(scene.object_friction),
                                float(scene.object_hunt_crossley_dissipation))
    if kind == "url":
        return _url_spec(scene.object)
    path = Path(resolve_path(scene.object))
    stat = path.stat() if path.is_file() else None
    return _file_spec(path, stat.st_mtime_ns if stat else 0, stat.st_size if stat else 0)


def expected_stiffness(scene):
    """The stiffness class that counts as correct for the scene's object: the scene's
    `object_stiffness` when given, else its model's (catalogue table or modulus)."""
    if scene.object_stiffness:
        return scene.object_stiffness
    spec = object_spec(scene)
    return spec.stiffness if spec is not None else ""


# ---------------------------------------------------------------------------------------
# Loading.

def _scale_sdf_inertia(root, mass_scale):
    for inertial in root.iter("inertial"):
        for element in [inertial.find("mass"), *inertial.find("inertia")]:
            element.text = repr(float(element.text) * mass_scale)


def _scale_urdf_inertia(root, mass_scale):
    for inertial in root.iter("inertial"):
        mass = inertial.find("mass")
        mass.set("value", repr(float(mass.get("value")) * mass_scale))
        inertia = inertial.find("inertia")
        for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
            if inertia is not None and inertia.get(key) is not None:
                inertia.set(key, repr(float(inertia.get(key)) * mass_scale))


def _absolute_uris(root, folder, suffix):
    """Mesh references relative to the model file made absolute, so the text loads
    from memory as it did from its file."""
    if suffix == ".sdf":
        items = [(e, None) for e in root.iter("uri")]
    else:
        items = [(e, "filename") for e in root.iter("mesh")]
    for element, attribute in items:
        value = element.text if attribute is None else element.get(attribute)
        if value and "://" not in value and not Path(value).is_absolute():
            absolute = str((folder / value).resolve())
            if attribute is None:
                element.text = absolute
            else:
                element.set(attribute, absolute)


def scaled_model(spec, mass_scale):
    """(text, 'sdf' or 'urdf'): the object's model with its mass and rotational inertia
    times `mass_scale` (the same shape and material, lighter or heavier)."""
    ET.register_namespace("drake", "http://drake.mit.edu")
    if spec.model_text:
        root, suffix = ET.fromstring(spec.model_text), ".sdf"
    else:
        root, suffix = ET.parse(spec.model_path).getroot(), spec.model_path.suffix.lower()
        _absolute_uris(root, spec.model_path.parent, suffix)
    (_scale_sdf_inertia if suffix == ".sdf" else _scale_urdf_inertia)(root, mass_scale)
    return ET.tostring(root, encoding="unicode"), suffix[1:]


def add_object_model(parser, spec, mass_scale=1.0):
    """The object's model instance, added by `parser` (renamed if its model name is
    taken), its mass and inertia scaled when mass_scale is not 1."""
    parser.SetAutoRenaming(True)
    try:
        if mass_scale != 1.0:
            return parser.AddModelsFromString(*scaled_model(spec, mass_scale))[0]
        if spec.model_text:
            return parser.AddModelsFromString(spec.model_text, "sdf")[0]
        return parser.AddModels(url=spec.url)[0]
    finally:
        parser.SetAutoRenaming(False)
