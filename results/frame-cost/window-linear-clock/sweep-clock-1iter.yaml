# The windowed estimator at 1 iteration per frame on its own clock (a fit every 5 frames, in
# effect 10 frames later, on a worker process): the real-time configuration's estimator, on
# scenarios/sweeps/window-linear.yaml's points, for the window table against the full batch.
name: window-linear-clock1
base: ../../../scenarios/linear-headwind5.yaml
grid:
  estimator:
    - {window: 100, iterations: 1, period_frames: 5, latency_frames: 10}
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
