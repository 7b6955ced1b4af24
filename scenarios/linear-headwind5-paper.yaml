# The paper's first §VII run in paper mode: headwind5-paper's estimator, measurement
# and controller on the reduced-order model with known parameters (a point plant: the
# camera is at its CG, and it has no ground effect).
extends: headwind5-paper.yaml
name: linear-headwind5-paper
plant:
  kind: linear
