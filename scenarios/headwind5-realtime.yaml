# headwind5 (the landing controller) in its real-time setting (README, "Per-frame
# cost"): the bounded-cost estimator, a 100-frame window at 3 iterations per frame, and the
# landing MPC's cheaper QP: the plan's input held over 10-frame blocks after its first 5
# frames, the soft rows on every 3rd plan frame, the condensed form (about 120 variables
# instead of 800). headwind5 itself keeps the paper's full batch and the full QP.
extends: headwind5.yaml
name: headwind5-realtime
estimator:
  window: 100
  iterations: 3
controller:
  formulation: condensed
  move_block_frames: 10
  soft_row_frames: 3
