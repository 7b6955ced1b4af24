# A short approach for CI: 150 m out, so the run lasts a few seconds.
extends: headwind5.yaml
name: smoke
start:
  distance_m: 150.0
estimator:
  start_s: 1.0
controller:
  engage_s: 1.5
