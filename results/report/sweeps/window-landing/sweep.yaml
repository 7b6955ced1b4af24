# The bounded-cost estimator against the paper's full batch under the real-time landing
# controller (headwind5-realtime: the landing MPC's cheaper QP): window-jsbsim's
# 19 points (five headwinds at three excitation amplitudes, the 150 and 400 m starts, the two
# other weights) with the full batch at its shipped 2 iterations per frame and the 100-frame
# window at 3, and a 50-frame window at 3 (about half the Y-step's cost). Seed 0 for every
# run, so that runs differ only in the estimator.
# scripts/window_table.py --jsbsim compares the closed-loop metrics.
name: window-landing
base: ../headwind5-realtime.yaml
grid:
  estimator:
    - {window: all, iterations: 2}
    - {window: 100, iterations: 3}
    - {window: 50, iterations: 3}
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
