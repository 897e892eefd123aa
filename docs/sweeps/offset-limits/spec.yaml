experiment: transfer
scenario_file: ''
overrides: [duration_s=150]
trials: 34
seed: 1
trial_timeout_s: 900.0
parameters:
  scene.object: !Grid
    values: [paper_box, wood_block]
    every: 17
  scene.object_position_mm[1]: !Grid
    values: ['-220', '-217.5', '-215', '-212.5', '-210', '-207.5', '-205', '-202.5',
      '-200', '-197.5', '-195', '-192.5', '-190', '-187.5', '-185', '-182.5', '-180']
    every: 1
variants:
  paper: [finger_controller.force_limit=measured, finger_controller.carry_contact=ignore,
    finger_controller.pivot=ignore, finger_controller.release_settle_samples=0]
  robust: []
plugins: []
