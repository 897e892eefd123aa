# One fingertip dome on a force-driven x-y-z-twist carriage, 50 mm above the world
# origin; the station welds the object under it (scene.press_tilt_deg tilts it).
directives:
- add_model:
    name: press_rig
    file: package://tactile_drake/press_rig.sdf
- add_weld:
    parent: world
    child: press_rig::rig_base
    X_PC:
      translation: [0.0, 0.0, 0.05]
