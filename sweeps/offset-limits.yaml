# How far off the nominal grasp point can each object stand and still transfer? Each
# object at 17 offsets along z_AG, -20..+20 mm in 2.5 mm steps about the nominal -200
# mm, everything else nominal: the largest offset at which each object still transfers,
# with the default (robust) rules and the papers' rules, on the same scenes.
# Run: tactile-drake sweep offset-limits --out runs/sweep-offset-limits
experiment: transfer
# Two grids enumerate their product: trial i is object (i // 17) % 2 at offset i % 17.
trials: 34
seed: 1
trial_timeout_s: 900
parameters:
  scene.object: !Grid {values: [paper_box, wood_block], every: 17}
  # Quoted: a grid's values are YAML text, as a choice's.
  scene.object_position_mm[1]: !Grid {values: ["-220", "-217.5", "-215", "-212.5", "-210",
    "-207.5", "-205", "-202.5", "-200", "-197.5", "-195", "-192.5", "-190", "-187.5",
    "-185", "-182.5", "-180"], every: 1}
# The default first: the paired comparison reads "paper vs robust".
variants:
  robust: []
  paper: ["preset=paper"]
