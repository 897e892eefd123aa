experiment: transfer
scenario_file: ''
overrides: []
trials: 100
seed: 0
trial_timeout_s: 900.0
parameters:
  fingertip.friction:
    min: 0.5
    max: 1.0
  random_seed: !IntegerRange
    min: 0
    max: 1000000
  scene.object: !Choice
    values: [paper_box, wood_block]
  scene.object_mass_scale:
    min: 0.5
    max: 3.0
  scene.object_position_mm[0]:
    min: 238.0
    max: 262.0
  scene.object_position_mm[1]:
    min: -212.0
    max: -188.0
  scene.object_yaw_deg:
    min: -15.0
    max: 15.0
  scene.place_surface_height_mm:
    min: 0.0
    max: 50.0
variants:
  fixed_grip: [finger_controller.grip=fixed]
  force_drop: [finger_controller.release=force_drop]
  known_height: [finger_controller.release=known_height]
  slip_direction: []
plugins: []
