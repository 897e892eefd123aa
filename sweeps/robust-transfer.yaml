# Does the default controller transfer unknown objects from arbitrary positions onto
# surfaces the carry clears, and never past F2? The default (robust) rules against the
# papers' rules exactly, on the same draws.
# Run: tactile-drake sweep robust-transfer --out runs/sweep-robust
experiment: transfer
trials: 100
seed: 1
# A run ends once the object is released and still; the transfer's duration_s (240 s) only
# caps it: after two re-grasps (~15 s each) a transfer onto the floor releases at ~165 s.
trial_timeout_s: 900
parameters:
  scene.object: !Choice {values: [paper_box, wood_block]}
  scene.place_surface_height_mm: !Uniform {min: 0, max: 35}
  scene.object_position_mm[0]: !Uniform {min: 240, max: 260}
  scene.object_position_mm[1]: !Uniform {min: -210, max: -190}
  scene.object_yaw_deg: !Uniform {min: -15, max: 15}
  fingertip.friction: !Uniform {min: 0.5, max: 1.0}
  random_seed: !IntegerRange {min: 0, max: 1000000}
# The default first: the paired comparison reads "paper vs robust".
variants:
  robust: []
  paper: ["preset=paper"]
