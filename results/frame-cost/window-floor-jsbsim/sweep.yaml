# The lowest-solver-floor windowed configurations, 100:2 and 50:3, against the full batch at
# 2 iterations on window-jsbsim's 19 points (JSBSim, the paper's MPC). window_table.py DIR --jsbsim.
name: window-floor-jsbsim
base: ../../../scenarios/headwind5-paper-mpc.yaml
grid:
  estimator:
    - {window: all, iterations: 2}
    - {window: 100, iterations: 2}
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
