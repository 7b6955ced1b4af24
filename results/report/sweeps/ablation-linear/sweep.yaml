# The ablation of scenarios/sweeps/ablation.yaml on the linear plant
# (linear-headwind5-paper.yaml: known parameters, so the table adds the final
# parameter errors). The camera lever arm and ground effect do not exist on this
# point plant, so four deviations one at a time, then all of them.
name: ablation-linear
base: ../linear-headwind5-paper.yaml
grid:
  excitation.random.enabled: [true]
  estimator.kind: [quantized, basic]
  seed: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19]
points:
  - {estimator.weighting: none, measurement.theta_rows: two, controller.terminal: hard, controller.horizon_shrink: false}
  - {estimator.weighting: interval, measurement.theta_rows: two, controller.terminal: hard, controller.horizon_shrink: false}
  - {estimator.weighting: none, measurement.theta_rows: all, controller.terminal: hard, controller.horizon_shrink: false}
  - {estimator.weighting: none, measurement.theta_rows: two, controller.terminal: soft, controller.horizon_shrink: false}
  - {estimator.weighting: none, measurement.theta_rows: two, controller.terminal: hard, controller.horizon_shrink: true}
  - {estimator.weighting: interval, measurement.theta_rows: all, controller.terminal: soft, controller.horizon_shrink: true}
