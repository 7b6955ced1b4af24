# The attribution study's points (scripts/attribution.py, `make attribution`): which part of
# the landing lands the aircraft. Every arm flies these same points with the same seeds (the
# quantized ones below; an arm replaces the estimator, or switches one of the landing
# controller's fallbacks off, with `harness sweep --where estimator.kind=quantized --set ...`).
# Harder than envelope-landing: a 160x120 camera among the choices, and moderate turbulence
# (JSBSim's milspec severity 3, where every interval stays sound; at 80x60 the detector sees
# no runway at all, so the study does not fly it).
base: ../headwind5.yaml
name: attribution
grid:
  estimator.kind: [quantized]
  # 1500 m against 7.5 m/s takes about 53 s to the threshold: leave room to land
  stop.max_time_s: [100.0]
samples:
  n: 60
  method: lhs
  ranges:
    wind.headwind_mps: [-2.5, 7.5]       # a 2.5 m/s tailwind to a 7.5 m/s headwind
    start.distance_m: [150, 1500]        # integers: whole metres
    weight_lb: [1900, 2550]
    excitation.amplitude_scale: [0.5, 1.5]
  choices:
    # width and height together: the field of view stays 32x24 deg
    camera:
      - {width_px: 160, height_px: 120}
      - {width_px: 320, height_px: 240}
      - {width_px: 640, height_px: 480}
    # calm, light or moderate turbulence (its gusts follow the run's seed)
    wind.turbulence:
      - {enabled: false}
      - {enabled: true, severity: 1, wind_at_20ft_mps: 2.0}
      - {enabled: true, severity: 3, wind_at_20ft_mps: 7.7}
