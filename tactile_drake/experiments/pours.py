"""The weight change's pours as a mass schedule: what the simulation applies to the cup
and what its analysis reports, from one definition below both."""

WATER_KG_PER_ML = 1e-3
POUR_STEP_S = 0.05  # mass updates while a pour runs


def mass_schedule(base_mass_kg, pours, pour_duration_s=0.0):
    """[(time_s, mass_kg)]: the object's mass from each time on; pours are
    [time_s, volume_ml] in increasing time, each spread linearly over pour_duration_s."""
    schedule, mass = [], base_mass_kg
    for time_s, volume_ml in pours:
        steps = max(1, int(round(pour_duration_s / POUR_STEP_S)))
        added = volume_ml * WATER_KG_PER_ML
        for k in range(1, steps + 1):
            schedule.append((float(time_s) + (k - 1) * pour_duration_s / steps,
                             mass + added * k / steps))
        mass += added
    return schedule
