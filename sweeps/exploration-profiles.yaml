# Contour following (seed 002 Fig. 7) over sinusoidal objects of other periods and widths.
# Run: tactile-drake sweep exploration-profiles --out runs/sweep-profiles
experiment: exploration
trials: 10
seed: 0
parameters:
  exploration.object.periods: !Choice {values: ["1", "2", "3"]}
  exploration.object.min_width: !Uniform {min: 0.003, max: 0.020}
variants:
  default: []
