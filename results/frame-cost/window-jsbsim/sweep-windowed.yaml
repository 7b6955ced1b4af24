# The windowed estimator's accuracy sweep: the windowed configurations of
# scenarios/sweeps/window-jsbsim.yaml flown with the
# windowed estimator of commit 53bd69c (beyond 2W frames: one Gauss-Newton step per a-step, a
# 1e-6 duality gap on the Y-step's QPs). summary.csv beside it is the full batch's (all:2) rows
# of results/report/sweeps/window-jsbsim/summary.csv (the full batch's code is unchanged since: a re-run point gave
# the same final cost to every digit) plus this sweep's rows; window_table.md is
# scripts/window_table.py of it. The full batch's outcome names there are the older ones (touchdown, not landed), and its
# compute-p99 rows compare runs on differently loaded machines (the new ones at a load average
# near 10 on 2 cores): not comparable.
#
# The bounded-cost estimator (estimator.window) against the paper's full batch
# in the JSBSim closed loop: five headwinds, each at three excitation
# amplitudes (the closed loop is sensitive to any change, so single runs are
# anecdotes), plus the beyond-paper start distances and weights. The full
# batch at its shipped 2 iterations per frame; the 100-frame window at 3 and 4.
# Seed 0 (the scenarios') for every run, so that runs differ only in the estimator.
# scripts/window_table.py --jsbsim compares the closed-loop metrics.
name: window-jsbsim-new
base: ../../../scenarios/headwind5.yaml
grid:
  estimator:
    - {window: 100, iterations: 3}
    - {window: 100, iterations: 4}
points:
  - {seed: 0, wind: {headwind_mps: 0.0}, excitation: {amplitude_scale: 0.9}}
  - {seed: 0, wind: {headwind_mps: 0.0}, excitation: {amplitude_scale: 1.0}}
  - {seed: 0, wind: {headwind_mps: 0.0}, excitation: {amplitude_scale: 1.1}}
  - {seed: 0, wind: {headwind_mps: 2.5}, excitation: {amplitude_scale: 0.9}}
  - {seed: 0, wind: {headwind_mps: 2.5}, excitation: {amplitude_scale: 1.0}}
  - {seed: 0, wind: {headwind_mps: 2.5}, excitation: {amplitude_scale: 1.1}}
  - {seed: 0, wind: {headwind_mps: 5.0}, excitation: {amplitude_scale: 0.9}}
  - {seed: 0, wind: {headwind_mps: 5.0}, excitation: {amplitude_scale: 1.0}}
  - {seed: 0, wind: {headwind_mps: 5.0}, excitation: {amplitude_scale: 1.1}}
  - {seed: 0, wind: {headwind_mps: 7.5}, excitation: {amplitude_scale: 0.9}}
  - {seed: 0, wind: {headwind_mps: 7.5}, excitation: {amplitude_scale: 1.0}}
  - {seed: 0, wind: {headwind_mps: 7.5}, excitation: {amplitude_scale: 1.1}}
  - {seed: 0, wind: {headwind_mps: 10.0}, excitation: {amplitude_scale: 0.9}}
  - {seed: 0, wind: {headwind_mps: 10.0}, excitation: {amplitude_scale: 1.0}}
  - {seed: 0, wind: {headwind_mps: 10.0}, excitation: {amplitude_scale: 1.1}}
  - {seed: 0, start: {distance_m: 150.0}}
  - {seed: 0, start: {distance_m: 400.0}}
  - {seed: 0, weight_lb: 2200.0}
  - {seed: 0, weight_lb: 2550.0}
