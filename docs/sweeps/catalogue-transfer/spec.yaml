experiment: transfer
scenario_file: ''
overrides: []
trials: 100
seed: 7575
trial_timeout_s: 900.0
parameters:
  fingertip.friction: !Uniform
    min: 0.5
    max: 1.0
  random_seed: !IntegerRange
    min: 0
    max: 1000000
  scene.object: !Grid
    values: [aluminium_block, paper_cup, wood_block, paper_box]
    every: 1
  scene.object_position_mm[0]: !Uniform
    min: 240.0
    max: 260.0
  scene.object_position_mm[1]: !Uniform
    min: -210.0
    max: -190.0
  scene.object_yaw_deg: !Uniform
    min: -15.0
    max: 15.0
  scene.place_surface_height_mm: !Uniform
    min: 0.0
    max: 35.0
variants:
  default: []
plugins: []
