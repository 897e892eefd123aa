# Seed 000's promise, measured: unknown objects of various stiffness and surface, at
# arbitrary positions, carried onto unknown surfaces. Parametric boxes and upright
# cylinders (scene.object box | cylinder, station/objects.py) drawn over size, mass,
# hydroelastic modulus (a paper box's 1.5e5 Pa to an aluminium block's 2e7 Pa) and
# friction, placed off the grasping point and turned, onto a table 0-60 mm high. The
# default controller against the papers' rules, on the same draws.
#
# Each trial's metrics carry its label (metric.feasibility.*): feasible when two fingers
# hold its weight with at most 80 % of F2 each at Drake's combined friction
# 2 mu1 mu2 / (mu1 + mu2) of object and fingertips (m g <= 1.6 mu F2) and the table is
# under the highest carry the arm reaches. The class that counts as correct is the one
# the modulus (over the field's depth) calls for (objects.derived_stiffness; between its
# two thresholds either class counts).
# Run: tactile-drake sweep object-generalization --out runs/sweep-objects
experiment: transfer
trials: 200
# 6464: the draws of seeds 28, 2812 and 5151 were looked at while the rules were tuned
# (docs/sweeps/object-generalization), these never before the report.
seed: 6464
overrides:
  # 340 s: the fingers open 55 mm, each raise of the carry over a table costs ~20 s,
  # a re-grasp ~15 s (five at most).
  - "duration_s=340"
  # Open wide enough for a 55 mm object turned 15 deg and 10 mm off the grasping point
  # (its faces within 44 mm of it), the domes' surfaces at 45 mm.
  - "finger_controller.initial_fingertip_x_FG=[0.055, -0.055]"
  # Start the hand 90 mm above the floor: at the papers' 60 mm the domes stand in a
  # table higher than 50 mm.
  - "arm_trajectory.p_AG_initial=[0.15, 0.25, -0.1]"
trial_timeout_s: 1200
parameters:
  scene.object: !Choice {values: [box, cylinder]}
  scene.object_width_mm: !Uniform {min: 20, max: 55}
  scene.object_height_mm: !Uniform {min: 30, max: 80}
  scene.object_mass_kg: !Uniform {min: 0.005, max: 0.25}
  scene.object_hydroelastic_modulus: !LogUniform {min: 1.5e5, max: 2.0e7}
  scene.object_friction: !Uniform {min: 0.4, max: 1.0}
  scene.place_surface_height_mm: !Uniform {min: 0, max: 60}
  scene.object_position_mm[0]: !Uniform {min: 240, max: 260}
  scene.object_position_mm[1]: !Uniform {min: -210, max: -190}
  scene.object_yaw_deg: !Uniform {min: -15, max: 15}
  random_seed: !IntegerRange {min: 0, max: 1000000}
# The default first: the paired comparison reads "paper vs default".
variants:
  default: []
  paper: ["preset=paper"]
