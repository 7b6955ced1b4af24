# headwind5 (the landing controller) with the bounded-cost estimator: a 100-frame
# window at 3 iterations per frame (make bench; README, "Per-frame cost").
# headwind5 itself keeps the paper's full batch.
extends: headwind5.yaml
name: headwind5-realtime
estimator:
  window: 100
  iterations: 3
