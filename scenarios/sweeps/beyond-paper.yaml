# headwind5-paper-mpc (the paper's §VII run on JSBSim, the paper's MPC) and the cases beyond the paper:
# other winds, start distances and weights, each with the quantized and the
# basic estimator, and the oracle (true outputs) to tell estimation from
# control limits. scripts/criteria_table.py checks the acceptance criteria.
name: beyond-paper
base: ../headwind5-paper-mpc.yaml
grid:
  estimator.kind: [quantized, basic, oracle]
points:
  - {wind: {headwind_mps: 5.0}}
  - {wind: {headwind_mps: 0.0}}
  - {wind: {headwind_mps: 2.5}}
  - {wind: {headwind_mps: 7.5}}
  - {start: {distance_m: 150.0}}
  - {start: {distance_m: 400.0}}
  - {weight_lb: 2200.0}
  - {weight_lb: 2550.0}
