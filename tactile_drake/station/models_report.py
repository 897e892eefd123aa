"""A plain-text account of what the station loaded: models, joints, dofs, actuators and
the contact kind of every collision geometry."""

import math

from pydrake.multibody.tree import ModelInstanceIndex

from tactile_drake.station.builder import MakeStation, hydroelastic_geometry_names


def _joint_line(joint):
    limits = ""
    if joint.num_positions() == 1:
        lo, hi = joint.position_lower_limits()[0], joint.position_upper_limits()[0]
        unit, scale = (("mm", 1e3) if joint.type_name() == "prismatic"
                       else ("deg", 180 / math.pi))
        limits = f" [{lo * scale:.1f}, {hi * scale:.1f}] {unit}"
    return f"  joint {joint.name():18s} {joint.type_name():10s}{limits}"


def describe_models(station_config):
    _, station = MakeStation(station_config)
    plant = station.plant
    lines = [f"time step {station_config.plant_config.time_step} s, contact model "
             f"'{station_config.plant_config.contact_model}'"]
    for index in range(plant.num_model_instances()):
        model = ModelInstanceIndex(index)
        bodies = plant.GetBodyIndices(model)
        if not bodies:
            continue
        lines.append(f"\nmodel '{plant.GetModelInstanceName(model)}': {len(bodies)} bodies, "
                     f"{plant.num_positions(model)} positions, "
                     f"{plant.num_actuated_dofs(model)} actuated dofs")
        lines += [_joint_line(plant.get_joint(j)) for j in plant.GetJointIndices(model)
                  if plant.get_joint(j).num_positions() > 0]
    lines.append("\ncollision geometries:")
    for name, kind in sorted(hydroelastic_geometry_names(station.scene_graph).items()):
        lines.append(f"  {name:32s} {kind}")
    return "\n".join(lines)
