# The bounded-cost estimator (estimator.window) against the paper's full batch
# in the JSBSim closed loop of the paper's MPC (headwind5-paper-mpc): five headwinds, each at three excitation
# amplitudes (the closed loop is sensitive to any change, so single runs are
# anecdotes), plus the beyond-paper start distances and weights. The full
# batch at its shipped 2 iterations per frame; the 100-frame window at 3 and 4.
# Seed 0 (the scenarios') for every run, so that runs differ only in the estimator.
# scripts/window_table.py --jsbsim compares the closed-loop metrics.
name: window-jsbsim
base: ../headwind5-paper-mpc.yaml
grid:
  estimator:
    - {window: all, iterations: 2}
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
