# The ablation on JSBSim's c172p at headwind5: from paper mode
# (scenarios/headwind5-paper.yaml) each of the harness's deviations switched on alone
# (points 2-7: the interval-weighted cost, theta from all rows, a soft terminal
# constraint, the shrinking horizon, the camera 1.9 m ahead of the CG (c172p.yaml) with its signals
# moved to the CG, ground effect), then all of them (the last point: headwind5-paper-mpc's
# settings, headwind5's before the landing controller); each for the quantized and the basic estimator over 20 seeded random
# step excitations (excitation.random). scripts/ablation_table.py turns summary.csv
# into the table (success: landed or tracked, Wilson 95 % intervals, glide-slope
# error median and p90); `make report` runs it. The camera is switched by
# aircraft.camera_offset_x_m (0.0 paper, 1.9 the stock c172p), so those runs keep the
# base's airframe name c172p-cg in their scenario.yaml; nothing else differs from c172p.
name: ablation
base: ../headwind5-paper.yaml
grid:
  excitation.random.enabled: [true]
  estimator.kind: [quantized, basic]
  seed: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19]
points:
  - {estimator.weighting: none, measurement.theta_rows: two, controller.terminal: hard, controller.horizon_shrink: false, aircraft.camera_offset_x_m: 0.0, plant.ground_effect: false}
  - {estimator.weighting: interval, measurement.theta_rows: two, controller.terminal: hard, controller.horizon_shrink: false, aircraft.camera_offset_x_m: 0.0, plant.ground_effect: false}
  - {estimator.weighting: none, measurement.theta_rows: all, controller.terminal: hard, controller.horizon_shrink: false, aircraft.camera_offset_x_m: 0.0, plant.ground_effect: false}
  - {estimator.weighting: none, measurement.theta_rows: two, controller.terminal: soft, controller.horizon_shrink: false, aircraft.camera_offset_x_m: 0.0, plant.ground_effect: false}
  - {estimator.weighting: none, measurement.theta_rows: two, controller.terminal: hard, controller.horizon_shrink: true, aircraft.camera_offset_x_m: 0.0, plant.ground_effect: false}
  - {estimator.weighting: none, measurement.theta_rows: two, controller.terminal: hard, controller.horizon_shrink: false, aircraft.camera_offset_x_m: 1.9, plant.ground_effect: false}
  - {estimator.weighting: none, measurement.theta_rows: two, controller.terminal: hard, controller.horizon_shrink: false, aircraft.camera_offset_x_m: 0.0, plant.ground_effect: true}
  - {estimator.weighting: interval, measurement.theta_rows: all, controller.terminal: soft, controller.horizon_shrink: true, aircraft.camera_offset_x_m: 1.9, plant.ground_effect: true}
