"""Ground truth from the plant, for logging beside what the sensors measured: where the
hand, the dome centres and the object are in AG, the true contact force on each dome and
its normal part (what F1 and F2 bound), and whether the object touches anything other
than the fingertips (the ground).

Evaluated only when a logger publishes, never at the plant's step rate. The bodies' poses
come from the plant's geometry poses (a FramePoseVector, read by reference; the same X_WB
as the body-pose list, which is converted to Python objects on every read)."""

import collections

import numpy as np
from pydrake.common.value import Value
from pydrake.geometry import FramePoseVector
from pydrake.multibody.plant import ContactResults
from pydrake.systems.framework import LeafSystem


# Layout of the `truth` output.
TRUTH_FIELDS = {"p_AG_FG": 3, "p_AG_S1": 3, "p_AG_S2": 3, "p_AG_O": 3, "f_W_dome1": 3,
                "f_W_dome2": 3, "f_W_object_support": 3, "fn_W_dome1": 3, "fn_W_dome2": 3}
TRUTH_SIZE = sum(TRUTH_FIELDS.values())

Truth = collections.namedtuple("Truth", TRUTH_FIELDS)
Truth.__doc__ = "The `truth` vector by field (see TRUTH_FIELDS), each (..., 3)."


def truth_slices():
    """name -> slice into the `truth` vector."""
    slices, start = {}, 0
    for name, size in TRUTH_FIELDS.items():
        slices[name] = slice(start, start + size)
        start += size
    return slices


def truth_view(truth):
    """The logged `truth` (..., TRUTH_SIZE) as a Truth of views (..., 3), no copies."""
    truth = np.asarray(truth)
    if truth.shape[-1:] != (TRUTH_SIZE,):
        raise ValueError(f"truth: expected {TRUTH_SIZE} values per sample, got shape "
                         f"{truth.shape}")
    return Truth(**{name: truth[..., s] for name, s in truth_slices().items()})


def contact_forces(contact_results, dome_id_values, object_id_values, p_W_domes):
    """([f_W on each dome (3,), in the order of dome_id_values (its hydroelastic contacts,
    as contact_summary.dome_contact_summary sums them), then the total force (W) on the
    object from everything but the domes (3,)], [the normal part of f_W on each dome
    (3,)]) in N, in one pass over the contacts. A contact's normal is the line from its
    surface's centroid to the dome's centre p_W_domes[k] (3,): a sphere's pressure acts
    along its radii, so what is left of the force is the friction along the surface.
    The geometries are named by GeometryId.get_value() (ints: each pybind access, a
    GeometryId's hash or comparison too, costs about a microsecond)."""
    f_domes = [np.zeros(3) for _ in dome_id_values]
    fn_domes = [np.zeros(3) for _ in dome_id_values]
    f_support = np.zeros(3)
    for i in range(contact_results.num_hydroelastic_contacts()):
        info = contact_results.hydroelastic_contact_info(i)
        s = info.contact_surface()
        id_M, id_N = s.id_M().get_value(), s.id_N().get_value()
        if id_M in dome_id_values or id_N in dome_id_values:
            f = info.F_Ac_W().translational()  # on the body of M
            for k, gid in enumerate(dome_id_values):
                if gid in (id_M, id_N):
                    f_dome = f if gid == id_M else -f
                    f_domes[k] += f_dome
                    n_W = p_W_domes[k] - s.centroid()
                    n_W /= np.linalg.norm(n_W)
                    fn_domes[k] += (f_dome @ n_W) * n_W
        elif id_M in object_id_values or id_N in object_id_values:
            f = info.F_Ac_W().translational()
            f_support += f if id_M in object_id_values else -f
    for i in range(contact_results.num_point_pair_contacts()):
        info = contact_results.point_pair_contact_info(i)
        pair = info.point_pair()
        id_A, id_B = pair.id_A.get_value(), pair.id_B.get_value()
        if (id_A in dome_id_values or id_B in dome_id_values
                or not (id_A in object_id_values or id_B in object_id_values)):
            continue
        f = info.contact_force()  # on body B
        f_support += f if id_B in object_id_values else -f
    return f_domes + [f_support], fn_domes


class TruthProbe(LeafSystem):
    """Inputs `geometry_poses`, `contact_results` (from the plant); output `truth`
    (TRUTH_SIZE, see TRUTH_FIELDS; positions m, forces N)."""

    def __init__(self, station):
        super().__init__()
        if station.object_body is None:
            raise ValueError("truth probe: the station has no object (scene.object is "
                             "''): nothing to report the pose and support of")
        plant = station.plant
        self._plant = plant
        self._X_W_AG_inverse = station.X_W_AG.inverse()
        # The dome centres (S) for the contacts' normals, in the order of the dome ids.
        frames = [plant.GetFrameByName("FG"),
                  *(station.sensor_frames[name] for name in station.dome_geometry_ids)]
        self._frames = [(plant.GetBodyFrameIdOrThrow(f.body().index()),
                         f.GetFixedPoseInBodyFrame()) for f in frames]
        self._object_frame = plant.GetBodyFrameIdOrThrow(station.object_body.index())
        self._dome_ids = [g.get_value() for g in station.dome_geometry_ids.values()]
        self._object_ids = frozenset(
            g.get_value() for g in plant.GetCollisionGeometriesForBody(station.object_body))
        self._poses_port = self.DeclareAbstractInputPort(
            "geometry_poses", Value(FramePoseVector()))
        self._contact_port = self.DeclareAbstractInputPort(
            "contact_results", Value(ContactResults()))
        self.DeclareVectorOutputPort("truth", TRUTH_SIZE, self.CalcTruth)

    def CalcTruth(self, context, output):
        poses = self._poses_port.Eval(context)
        X_AG_W = self._X_W_AG_inverse
        positions = [(X_AG_W @ poses.value(frame_id) @ X_BF).translation()
                     for frame_id, X_BF in self._frames]
        positions.append((X_AG_W @ poses.value(self._object_frame)).translation())
        p_W_domes = [(poses.value(frame_id) @ X_BS).translation()
                     for frame_id, X_BS in self._frames[1:3]]
        forces, normal_forces = contact_forces(self._contact_port.Eval(context),
                                               self._dome_ids, self._object_ids, p_W_domes)
        output.SetFromVector(np.concatenate(positions + forces + normal_forces))
