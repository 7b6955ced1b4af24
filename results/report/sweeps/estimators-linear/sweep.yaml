# The paper's first §VII experiment, five times over: the reduced-order model with
# known parameters (linear-headwind5), quantized against basic (and the oracle,
# the best this model structure can do), open loop (the excitation continues,
# the MPC never engages) and closed loop (MPC from 3 s). The five points differ
# in excitation amplitude and initial height offset; `make estimators` turns
# summary.csv into the README's table (scripts/estimator_table.py).
name: estimators-linear
base: ../linear-headwind5.yaml
grid:
  estimator.kind: [quantized, basic, oracle]
  controller.engage_s: [3.0, 1000.0]
points:
  - {seed: 0, excitation: {amplitude_scale: 1.0}, start: {height_offset_m: 0.0}}
  - {seed: 1, excitation: {amplitude_scale: 0.8}, start: {height_offset_m: 1.0}}
  - {seed: 2, excitation: {amplitude_scale: 1.2}, start: {height_offset_m: -1.0}}
  - {seed: 3, excitation: {amplitude_scale: 0.9}, start: {height_offset_m: 2.0}}
  - {seed: 4, excitation: {amplitude_scale: 1.1}, start: {height_offset_m: -0.5}}
