# How often does touch alone get an unknown object onto an unknown surface, and against
# what alternatives? The papers' release rule and three baselines on the same draws.
# Run: tactile-drake sweep transfer-robustness --out runs/sweep-transfer
experiment: transfer
trials: 100
seed: 0
trial_timeout_s: 900
parameters:
  scene.object: !Choice {values: [paper_box, wood_block]}
  scene.place_surface_height_mm: !Uniform {min: 0, max: 50}
  scene.object_position_mm[0]: !Uniform {min: 238, max: 262}
  scene.object_position_mm[1]: !Uniform {min: -212, max: -188}
  scene.object_yaw_deg: !Uniform {min: -15, max: 15}
  scene.object_mass_scale: !Uniform {min: 0.5, max: 3.0}
  fingertip.friction: !Uniform {min: 0.5, max: 1.0}
  random_seed: !IntegerRange {min: 0, max: 1000000}
# The papers' rules first: every other variant is compared with it pair by pair. The
# default controller (robust: the adaptive grip, F2 on the predicted force, a carry that
# goes over what it meets, too heavy set down, a lost grip stops the arm)
# next; the baselines change one of the papers' rules.
variants:
  paper: ["preset=paper"]
  robust: []
  force_drop: ["preset=paper", "finger_controller.release=force_drop"]
  known_height: ["preset=paper", "finger_controller.release=known_height"]
  fixed_grip: ["preset=paper", "finger_controller.grip=fixed"]
