# headwind5 with the bounded-cost estimator: a 100-frame window at 3
# iterations per frame, p99 compute per frame inside the 20 ms of a 50 fps
# camera (make bench; README, "Per-frame cost"). headwind5 itself keeps the
# paper's full batch.
extends: headwind5.yaml
name: headwind5-realtime
estimator:
  window: 100
  iterations: 3
