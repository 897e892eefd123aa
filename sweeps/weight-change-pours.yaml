# Sudden weight changes of seed 001 Fig. 6 drawn at random: does the cup stay in the grip?
# Run: tactile-drake sweep weight-change-pours --out runs/sweep-pours
experiment: weight-change
trials: 20
seed: 0
parameters:
  weight_change.pours[0][1]: !Uniform {min: 20, max: 80}
  weight_change.pours[1][1]: !Uniform {min: 10, max: 40}
  weight_change.pours[2][1]: !Uniform {min: 10, max: 30}
  random_seed: !IntegerRange {min: 0, max: 1000000}
variants:
  default: []
