# The bounded-cost estimator (estimator.window) against the paper's full batch
# in the JSBSim closed loop: headwind5 and the beyond-paper cases (winds, start
# distances, weights), the quantized estimator at 2 and 3 iterations per frame.
# scripts/window_table.py --jsbsim compares the closed-loop metrics.
name: window-jsbsim
base: ../headwind5.yaml
grid:
  estimator.window: [all, 100]
  estimator.iterations: [2, 3]
points:
  - {wind: {headwind_mps: 5.0}}
  - {wind: {headwind_mps: 0.0}}
  - {wind: {headwind_mps: 2.5}}
  - {wind: {headwind_mps: 7.5}}
  - {start: {distance_m: 150.0}}
  - {start: {distance_m: 400.0}}
  - {weight_lb: 2200.0}
  - {weight_lb: 2550.0}
