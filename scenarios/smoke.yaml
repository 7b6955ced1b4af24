# A short approach for CI: the shipped defaults (headwind5) from 200 m, about 8 s of
# flight, flown to a landing on the camera alone. The paper's MPC on the same short
# approach is smoke-paper-mpc.
extends: headwind5.yaml
name: smoke
start:
  distance_m: 200.0
