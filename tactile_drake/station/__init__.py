"""The station: the plant and scene graph built from a `StationConfig` (arm, object,
surfaces, fingertips, Meshcat), the model package and object catalogue it loads, and the
instruments on the plant side (truth probe, contact summary)."""
