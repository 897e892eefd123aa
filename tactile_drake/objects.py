"""The catalog of the experiments' objects: where each model lives and how it stands."""

import dataclasses as dc


@dc.dataclass(frozen=True)
class ObjectSpec:
    url: str
    base_depth: float  # m, from its base up to its body frame origin
    top_height: float  # m, from its body frame origin up to its top face
    half_width: float  # m, half its size along the fingers' closing direction
    welded: bool = False  # fixed to the world instead of resting free
    stiffness: str = ""  # the class the papers give it: 'soft' or 'hard'


def _url(name):
    return f"package://tactile_drake/objects/{name}.sdf"


OBJECTS = {
    "paper_box": ObjectSpec(_url("paper_box"), 0.020, 0.020, 0.020, stiffness="soft"),
    "wood_block": ObjectSpec(_url("wood_block"), 0.020, 0.020, 0.020, stiffness="hard"),
    "aluminium_block": ObjectSpec(_url("aluminium_block"), 0.015, 0.015, 0.015, stiffness="hard"),
    "paper_cup": ObjectSpec(_url("paper_cup"), 0.030, 0.030, 0.020, stiffness="soft"),
    # The mesh's base is its z = 0 plane, its top 30 mm above; its width varies
    # (sinusoid_profile.py).
    "sinusoid_object": ObjectSpec(_url("sinusoid_object"), 0.0, 0.030, 0.015, welded=True,
                                  stiffness="hard"),
}
