# The 11-dof arm with its shoulder 240 mm above the floor (floor top at z_W = 0).
# The station adds the experiment's object and the place table from the scenario.
directives:
- add_model:
    name: arm
    file: package://tactile_drake/arm.sdf
- add_weld:
    parent: world
    child: arm::torso
    X_PC:
      translation: [0.0, 0.0, 0.24]
- add_model:
    name: floor
    file: package://tactile_drake/objects/floor.sdf
- add_weld:
    parent: world
    child: floor::body
