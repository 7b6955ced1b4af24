# The real-time configuration's estimator (100:2 on its own clock, N = 5, L = 10) on
# scenarios/sweeps/window-jsbsim.yaml's points.
name: window-jsbsim-clock
base: ../../../scenarios/headwind5-paper-mpc.yaml
grid:
  estimator:
    - {window: 100, iterations: 2, period_frames: 5, latency_frames: 10}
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
