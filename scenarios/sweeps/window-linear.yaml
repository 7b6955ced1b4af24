# The bounded-cost estimator (estimator.window) against the paper's full batch
# on the reduced-order model with known parameters: ten excitation / height
# points, open loop (the MPC never engages) and closed loop (MPC from 3 s),
# the full batch at the shipped 2 iterations per frame and a 100-frame window
# at 2, 3 and 4. scripts/window_table.py turns summary.csv into the README's
# table (median final parameter errors, ratio to the full batch, compute p99).
name: window-linear
base: ../linear-headwind5.yaml
grid:
  estimator.window: [all, 100]
  estimator.iterations: [2, 3, 4]
  controller.engage_s: [3.0, 1000.0]
points:
  - {seed: 0, excitation: {amplitude_scale: 1.0}, start: {height_offset_m: 0.0}}
  - {seed: 1, excitation: {amplitude_scale: 0.8}, start: {height_offset_m: 1.0}}
  - {seed: 2, excitation: {amplitude_scale: 1.2}, start: {height_offset_m: -1.0}}
  - {seed: 3, excitation: {amplitude_scale: 0.9}, start: {height_offset_m: 2.0}}
  - {seed: 4, excitation: {amplitude_scale: 1.1}, start: {height_offset_m: -0.5}}
  - {seed: 5, excitation: {amplitude_scale: 0.85}, start: {height_offset_m: -1.5}}
  - {seed: 6, excitation: {amplitude_scale: 1.15}, start: {height_offset_m: 1.5}}
  - {seed: 7, excitation: {amplitude_scale: 0.95}, start: {height_offset_m: 0.5}}
  - {seed: 8, excitation: {amplitude_scale: 1.05}, start: {height_offset_m: -2.0}}
  - {seed: 9, excitation: {amplitude_scale: 1.25}, start: {height_offset_m: 0.0}}
