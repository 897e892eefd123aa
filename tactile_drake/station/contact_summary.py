"""Reduce the plant's abstract ContactResults to a small vector per fingertip dome, for
logging and for checking the contact model (is the dome's contact hydroelastic, and with
what force?)."""

import numpy as np
from pydrake.systems.framework import LeafSystem
from pydrake.multibody.plant import ContactResults
from pydrake.common.value import Value

from tactile_drake.sensor.contact_filter import dome_contacts

# Per dome: f_W (3, force ON the dome, N), number of hydroelastic faces, number of point
# contacts (a fallback that the sensor cannot read).
SUMMARY_SIZE = 5


def dome_contact_summary(contact_results, dome_geometry_id):
    """[f_W (3), hydroelastic faces, point contacts] for the contacts touching the dome."""
    f_W = np.zeros(3)
    faces = 0
    for info, surface, sign in dome_contacts(contact_results, dome_geometry_id):
        f_W += sign * info.F_Ac_W().translational()
        faces += surface.num_faces()
    points = 0
    for i in range(contact_results.num_point_pair_contacts()):
        pair = contact_results.point_pair_contact_info(i).point_pair()
        if dome_geometry_id in (pair.id_A, pair.id_B):
            points += 1
    return np.concatenate([f_W, [faces, points]])


class ContactSummary(LeafSystem):
    """Input `contact_results`; output `summary`: SUMMARY_SIZE values per dome, in the
    order of `dome_geometry_ids`. Evaluated only when something asks (the loggers' publish
    period), never at the plant's step rate."""

    def __init__(self, dome_geometry_ids):
        super().__init__()
        self._ids = list(dome_geometry_ids)
        self._contact_port = self.DeclareAbstractInputPort(
            "contact_results", Value(ContactResults()))
        self.DeclareVectorOutputPort("summary", SUMMARY_SIZE * len(self._ids),
                                     self.CalcSummary)

    def CalcSummary(self, context, output):
        results = self._contact_port.Eval(context)
        output.SetFromVector(np.concatenate(
            [dome_contact_summary(results, gid) for gid in self._ids]))
