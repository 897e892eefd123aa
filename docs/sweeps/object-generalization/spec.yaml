experiment: transfer
scenario_file: ''
overrides: [duration_s=340, 'finger_controller.initial_fingertip_x_FG=[0.055, -0.055]', 'arm_trajectory.p_AG_initial=[0.15,
    0.25, -0.1]']
trials: 200
seed: 6464
trial_timeout_s: 1200.0
parameters:
  random_seed: !IntegerRange
    min: 0
    max: 1000000
  scene.object: !Choice
    values: [box, cylinder]
  scene.object_friction: !Uniform
    min: 0.4
    max: 1.0
  scene.object_height_mm: !Uniform
    min: 30.0
    max: 80.0
  scene.object_hydroelastic_modulus: !LogUniform
    min: 150000.0
    max: 20000000.0
  scene.object_mass_kg: !Uniform
    min: 0.005
    max: 0.25
  scene.object_position_mm[0]: !Uniform
    min: 240.0
    max: 260.0
  scene.object_position_mm[1]: !Uniform
    min: -210.0
    max: -190.0
  scene.object_width_mm: !Uniform
    min: 20.0
    max: 55.0
  scene.object_yaw_deg: !Uniform
    min: -15.0
    max: 15.0
  scene.place_surface_height_mm: !Uniform
    min: 0.0
    max: 60.0
variants:
  default: []
  paper: [preset=paper]
plugins: []
