# The attribution study's coarse-camera regime (scripts/attribution.py --sweep ...): the
# landing envelope's ranges with a 160x120 camera, where one pixel spans 0.2 deg and an
# interval's centre can sit a tenth of a degree from the truth. Every arm flies these same
# points with the same seeds (the quantized ones below; an arm replaces the estimator with
# `harness sweep --where estimator.kind=quantized --set estimator.kind=...`). Starts to
# 1,000 m: the runway's width is 9 pixels there at 160x120.
base: ../headwind5.yaml
name: attribution-coarse-near
grid:
  estimator.kind: [quantized]
  stop.max_time_s: [100.0]
  camera.width_px: [160]
  camera.height_px: [120]
samples:
  n: 100
  method: lhs
  ranges:
    wind.headwind_mps: [-2.5, 7.5]       # a 2.5 m/s tailwind to a 7.5 m/s headwind
    start.distance_m: [150, 500]         # integers: whole metres
    weight_lb: [1900, 2550]
    excitation.amplitude_scale: [0.5, 1.5]
  choices:
    # calm or light turbulence (its gusts follow the run's seed, which every arm shares)
    wind.turbulence:
      - {enabled: false}
      - {enabled: true, severity: 1, wind_at_20ft_mps: 2.0}
# added on the command line (harness sweep --set / --where)
set:
  estimator.kind: quantized
  controller.kalman_theta_noise_deg: 0
where:
  estimator.kind: quantized
