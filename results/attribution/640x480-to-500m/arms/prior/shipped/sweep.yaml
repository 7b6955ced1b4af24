# The attribution study's 640x480 regime (scripts/attribution.py --sweep ...): 100 points over
# the landing envelope's wind, weight and excitation ranges, starts to 500 m, drawn apart from
# attribution-coarse-near's (the draw is seeded by the sweep's name). Every arm flies these
# same points with the same seeds (the quantized ones below; an arm replaces the estimator with
# `harness sweep --where estimator.kind=quantized --set estimator.kind=...`).
base: ../headwind5.yaml
name: attribution-near
grid:
  estimator.kind: [quantized]
  stop.max_time_s: [100.0]
  camera.width_px: [640]
  camera.height_px: [480]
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
  estimator.kind: prior
where:
  estimator.kind: quantized
