# The landing envelope of the landing controller (headwind5, the defaults: landing_mpc,
# the exp_sink flare, trim until the runway is measured; before they were the defaults
# this base was headwind5-landing.yaml, which resolved to the same scenario and run ids),
# sampled as envelope.yaml samples the paper's controller. 100 points drawn by a Latin hypercube (each range cut
# into 100 strata, one point in each; the choices split as evenly as the draw
# allows), every point flown with the quantized estimator and with the oracle
# (true outputs), so a failure is told apart as estimation or control.
# 200 runs of 10-60 s: `make sweep SWEEP=envelope-landing ARGS="--workers 2"`;
# results in results/sweeps/envelope-landing/ (summary.csv with every sampled value,
# rate_by_key.png, scatter_outcomes.png, report.md with the rate of each
# outcome and its Wilson 95 % interval per estimator).
base: ../headwind5.yaml
name: envelope-landing
grid:
  estimator.kind: [quantized, oracle]
  # 1500 m against 7.5 m/s takes about 53 s to the threshold: leave room to land
  stop.max_time_s: [100.0]
samples:
  n: 100
  method: lhs
  ranges:
    wind.headwind_mps: [-2.5, 7.5]       # a 2.5 m/s tailwind to a 7.5 m/s headwind
    start.distance_m: [150, 1500]        # integers: whole metres
    weight_lb: [1900, 2550]
    excitation.amplitude_scale: [0.5, 1.5]
  choices:
    # width and height together: the field of view stays 32x24 deg
    camera:
      - {width_px: 320, height_px: 240}
      - {width_px: 640, height_px: 480}
      - {width_px: 1920, height_px: 1440}
    # light turbulence on or off (its gusts follow the run's seed: a point's two estimators fly different gusts)
    wind.turbulence:
      - {enabled: false}
      - {enabled: true, severity: 1, wind_at_20ft_mps: 2.0}
# added on the command line (harness sweep --set / --where)
set:
  camera.horizon: false
  estimator.window: 100
  estimator.iterations: 2
  estimator.period_frames: 5
  estimator.latency_frames: 10
  controller.formulation: condensed
  controller.move_block_frames: 10
  controller.soft_row_frames: 3
  controller.plan_latency_frames: 1
where:
  estimator.kind: quantized
  camera.width_px:
  - 320
  - 640
