# Should controller.theta0_guard_deg be on by default? The guard holds
# the last command while the estimate's equilibrium pitch |theta_0| =
# |b_4 / C_theta_to_v| exceeds the bound (it runs off as C_theta_to_v crosses
# zero). headwind5's own settings (quantized estimator, full batch) on the linear
# plant and on JSBSim's c172p, guard off (0) and at 20 deg, over 20 seeded random
# step excitations (excitation.random) each: 80 runs.
# scripts/guard_table.py turns summary.csv into the README's table.
name: theta0-guard
base: ../headwind5.yaml
grid:
  plant.kind: [linear, jsbsim]
  controller.theta0_guard_deg: [0.0, 20.0]
  excitation.random.enabled: [true]
  seed: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19]
