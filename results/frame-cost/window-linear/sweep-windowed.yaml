# The windowed estimator's accuracy sweep: the windowed configurations of
# scenarios/sweeps/window-linear.yaml flown with the
# windowed estimator of commit 53bd69c (beyond 2W frames: one Gauss-Newton step per a-step, a
# 1e-6 duality gap on the Y-step's QPs). summary.csv beside it is the full batch's (all:2) rows
# of results/report/sweeps/window-linear/summary.csv (the full batch's code is unchanged since: a re-run point gave
# the same final cost to every digit) plus this sweep's rows; window_table.md is
# scripts/window_table.py of it. The full batch's outcome names there are the older ones (touchdown, not landed), and its
# compute-p99 rows compare runs on differently loaded machines (the new ones at a load average
# near 10 on 2 cores): not comparable.
#
# The bounded-cost estimator (estimator.window) against the paper's full batch
# on the reduced-order model with known parameters: 30 excitation / height
# points, open loop (the MPC never engages: every configuration sees the same
# measurements) and closed loop (MPC from 3 s: each configuration flies its own
# trajectory). The full batch at its shipped 2 iterations per frame (and at 3,
# to show how far the reference itself moves with one more iteration); the
# 100-frame window at 3 and 4. scripts/window_table.py turns summary.csv into
# the README's table (median final parameter errors, ratio to the full batch).
name: window-linear-new
base: ../../../scenarios/linear-headwind5.yaml
grid:
  estimator:
    - {window: 100, iterations: 3}
    - {window: 100, iterations: 4}
  controller.engage_s: [3.0, 1000.0]
points:
  - {seed: 0, excitation: {amplitude_scale: 0.800}, start: {height_offset_m: -2.00}}
  - {seed: 1, excitation: {amplitude_scale: 0.909}, start: {height_offset_m: -0.48}}
  - {seed: 2, excitation: {amplitude_scale: 1.017}, start: {height_offset_m: 1.03}}
  - {seed: 3, excitation: {amplitude_scale: 1.126}, start: {height_offset_m: -1.59}}
  - {seed: 4, excitation: {amplitude_scale: 1.234}, start: {height_offset_m: -0.07}}
  - {seed: 5, excitation: {amplitude_scale: 0.878}, start: {height_offset_m: 1.45}}
  - {seed: 6, excitation: {amplitude_scale: 0.986}, start: {height_offset_m: -1.17}}
  - {seed: 7, excitation: {amplitude_scale: 1.095}, start: {height_offset_m: 0.34}}
  - {seed: 8, excitation: {amplitude_scale: 1.203}, start: {height_offset_m: 1.86}}
  - {seed: 9, excitation: {amplitude_scale: 0.847}, start: {height_offset_m: -0.76}}
  - {seed: 10, excitation: {amplitude_scale: 0.955}, start: {height_offset_m: 0.76}}
  - {seed: 11, excitation: {amplitude_scale: 1.064}, start: {height_offset_m: -1.86}}
  - {seed: 12, excitation: {amplitude_scale: 1.172}, start: {height_offset_m: -0.34}}
  - {seed: 13, excitation: {amplitude_scale: 0.816}, start: {height_offset_m: 1.17}}
  - {seed: 14, excitation: {amplitude_scale: 0.924}, start: {height_offset_m: -1.45}}
  - {seed: 15, excitation: {amplitude_scale: 1.033}, start: {height_offset_m: 0.07}}
  - {seed: 16, excitation: {amplitude_scale: 1.141}, start: {height_offset_m: 1.59}}
  - {seed: 17, excitation: {amplitude_scale: 1.250}, start: {height_offset_m: -1.03}}
  - {seed: 18, excitation: {amplitude_scale: 0.893}, start: {height_offset_m: 0.48}}
  - {seed: 19, excitation: {amplitude_scale: 1.002}, start: {height_offset_m: 2.00}}
  - {seed: 20, excitation: {amplitude_scale: 1.110}, start: {height_offset_m: -0.62}}
  - {seed: 21, excitation: {amplitude_scale: 1.219}, start: {height_offset_m: 0.90}}
  - {seed: 22, excitation: {amplitude_scale: 0.862}, start: {height_offset_m: -1.72}}
  - {seed: 23, excitation: {amplitude_scale: 0.971}, start: {height_offset_m: -0.21}}
  - {seed: 24, excitation: {amplitude_scale: 1.079}, start: {height_offset_m: 1.31}}
  - {seed: 25, excitation: {amplitude_scale: 1.188}, start: {height_offset_m: -1.31}}
  - {seed: 26, excitation: {amplitude_scale: 0.831}, start: {height_offset_m: 0.21}}
  - {seed: 27, excitation: {amplitude_scale: 0.940}, start: {height_offset_m: 1.72}}
  - {seed: 28, excitation: {amplitude_scale: 1.048}, start: {height_offset_m: -0.90}}
  - {seed: 29, excitation: {amplitude_scale: 1.157}, start: {height_offset_m: 0.62}}
