# The catalogue's four graspable objects on robust-transfer's envelope, the default
# controller alone: does each transfer from arbitrary positions onto surfaces the carry
# clears, within F2? The objects in turn (a grid), the rest drawn.
# Run: tactile-drake sweep catalogue-transfer --out runs/sweep-catalogue
experiment: transfer
trials: 100
# 7575: seeds 2028's and 4242's draws were looked at while the rules were tuned, these
# never before the report (docs/sweeps/catalogue-transfer).
seed: 7575
trial_timeout_s: 900
parameters:
  scene.object: !Grid {values: [aluminium_block, paper_cup, wood_block, paper_box], every: 1}
  scene.place_surface_height_mm: !Uniform {min: 0, max: 35}
  scene.object_position_mm[0]: !Uniform {min: 240, max: 260}
  scene.object_position_mm[1]: !Uniform {min: -210, max: -190}
  scene.object_yaw_deg: !Uniform {min: -15, max: 15}
  fingertip.friction: !Uniform {min: 0.5, max: 1.0}
  random_seed: !IntegerRange {min: 0, max: 1000000}
variants:
  default: []
