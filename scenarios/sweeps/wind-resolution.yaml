# Headwind x camera resolution x estimator, with two excitation amplitudes as
# replicates (80 runs), on headwind5-paper-mpc (the paper's MPC). Without
# turbulence nothing in a JSBSim run is random, so seeds would only repeat the
# same run; the excitation amplitude is what varies between replicates instead.
# `make sweep SWEEP=wind-resolution ARGS="--workers 2"`; results in
# results/sweeps/wind-resolution/ (summary.csv, heatmap_*.png, report.md).
base: ../headwind5-paper-mpc.yaml
name: wind-resolution
grid:
  wind.headwind_mps: [-5.0, 0.0, 5.0, 10.0, 15.0]
  # a section key takes partial mappings, so width and height change together
  # (the field of view stays 32x24 deg: only the pixel size changes)
  camera:
    - {width_px: 320, height_px: 240}
    - {width_px: 640, height_px: 480}
    - {width_px: 1280, height_px: 960}
    - {width_px: 1920, height_px: 1440}
  estimator.kind: [quantized, basic]
  excitation.amplitude_scale: [1.0, 0.8]
