experiment: transfer
scenario_file: ''
overrides: [duration_s=150]
trials: 100
seed: 1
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
  scene.object_position_mm[0]:
    min: 240.0
    max: 260.0
  scene.object_position_mm[1]:
    min: -210.0
    max: -190.0
  scene.object_yaw_deg:
    min: -15.0
    max: 15.0
  scene.place_surface_height_mm:
    min: 0.0
    max: 35.0
variants:
  paper: [finger_controller.force_limit=measured, finger_controller.carry_contact=ignore,
    finger_controller.pivot=ignore, finger_controller.hold_repush=classified, finger_controller.release_settle_samples=0]
  robust: []
plugins: []
