"""The catalogue of the experiments' objects: the one place model facts are read.

What an SDF says (mass, collision shape and its extent) is read from the model itself,
through Drake's Parser and the scene graph's inspector, once per process and only when
first asked for; what no SDF says (welded or free, the papers' stiffness class) is the
table below. `OBJECTS` maps a name to its ObjectSpec; listing or testing names does not
parse anything.
"""

import collections.abc
import dataclasses as dc
import itertools

import numpy as np
from pydrake.geometry import Box, Cylinder, Mesh, SceneGraph
from pydrake.multibody.plant import MultibodyPlant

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


@dc.dataclass(frozen=True)
class ObjectSpec:
    """One object: its model's facts (SI, in its body frame O) and its role."""
    name: str
    url: str
    mass_kg: float
    shape: str  # the collision geometry's kind: 'box', 'cylinder' or 'mesh'
    size: tuple  # box: edge lengths (x, y, z); cylinder: (radius, length); mesh: ()
    p_O_min: tuple  # the collision geometry's bounding box in O (m)
    p_O_max: tuple
    welded: bool = False
    stiffness: str = ""  # 'soft' or 'hard'

    @property
    def sdf_path(self):
        return MODELS_DIR / "objects" / f"{self.name}.sdf"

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


def _url(name):
    return f"package://tactile_drake/objects/{name}.sdf"


def _shape_facts(shape):
    """(kind, size, local bounding box corners (lo, hi)) of a collision shape."""
    if isinstance(shape, Box):
        size = (shape.width(), shape.depth(), shape.height())
        half = np.array(size) / 2
        return "box", size, -half, half
    if isinstance(shape, Cylinder):
        r, length = shape.radius(), shape.length()
        half = np.array([r, r, length / 2])
        return "cylinder", (r, length), -half, half
    if isinstance(shape, Mesh):
        hull = shape.GetConvexHull()
        V = np.array([hull.vertex(i) for i in range(hull.num_vertices())])
        return "mesh", (), V.min(axis=0), V.max(axis=0)
    raise ValueError(f"object catalogue: unsupported collision shape {type(shape).__name__}")


def _read_models():
    """Every catalogued object's spec, from its SDF parsed into one plant."""
    plant = MultibodyPlant(0.0)
    scene_graph = SceneGraph()
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    parser = make_parser(plant)
    inspector = scene_graph.model_inspector()
    specs = {}
    for name, (welded, stiffness) in _ROLES.items():
        instance = parser.AddModels(url=_url(name))[0]
        body = plant.GetBodyByName("body", instance)
        geometries = plant.GetCollisionGeometriesForBody(body)
        if len(geometries) != 1:
            raise ValueError(f"object catalogue: '{name}' must have one collision "
                             f"geometry, has {len(geometries)}")
        kind, size, lo, hi = _shape_facts(inspector.GetShape(geometries[0]))
        X_OG = inspector.GetPoseInFrame(geometries[0])
        corners = np.array([X_OG @ np.array(c) for c in itertools.product(*zip(lo, hi))])
        specs[name] = ObjectSpec(name=name, url=_url(name), mass_kg=body.default_mass(),
                                 shape=kind, size=tuple(float(v) for v in size),
                                 p_O_min=tuple(corners.min(axis=0).tolist()),
                                 p_O_max=tuple(corners.max(axis=0).tolist()),
                                 welded=welded, stiffness=stiffness)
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
