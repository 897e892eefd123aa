"""The sensor's input filter: of all the plant's hydroelastic contacts, those that touch
one dome, each with the sign that turns its wrench into the force on the dome."""


def dome_contacts(contact_results, dome_geometry_id):
    """[(info, surface, sign)]: the hydroelastic contacts of the dome, sign +1 when the
    dome is the surface's M (F_Ac_W is on the body of M; the face normal points into
    M), -1 when it is N. Empty when nothing touches the dome."""
    contacts = []
    for i in range(contact_results.num_hydroelastic_contacts()):
        info = contact_results.hydroelastic_contact_info(i)
        surface = info.contact_surface()
        if dome_geometry_id == surface.id_M():
            contacts.append((info, surface, 1.0))
        elif dome_geometry_id == surface.id_N():
            contacts.append((info, surface, -1.0))
    return contacts
