# The landing envelope with both axes on the camera: envelope-landing's ranges (its wind along
# the runway, start distance, weight, excitation and light turbulence), and a crosswind from
# either side up to the c172p's maximum demonstrated 7.7 m/s, a start off the centre line and
# off its heading, flown by lateral.kind vision with the quantized estimator and the oracle.
# The camera sees 50 deg across (the crosswind scenario's: a 12-deg crab keeps the runway's
# beginning in view to the flare). `envelope-landing` stays the paired, longitudinal baseline.
# The true-state reference of both axes at each point, without flying the sweep:
#   python scripts/reference_flight.py plan scenarios/sweeps/envelope-crosswind.yaml --set lateral.kind=vision \
#     --out results/lateral/reference-envelope-crosswind.csv
# 200 runs: `make sweep SWEEP=envelope-crosswind ARGS="--workers 2"` (not yet flown).
base: ../crosswind.yaml
name: envelope-crosswind
grid:
  estimator.kind: [quantized, oracle]
  stop.max_time_s: [100.0]
samples:
  n: 100
  method: lhs
  ranges:
    wind.headwind_mps: [-2.5, 7.5]
    wind.crosswind_mps: [-7.7, 7.7]      # from the right positive
    start.distance_m: [150, 1500]        # integers: whole metres
    start.lateral_offset_m: [-15.0, 15.0]
    start.heading_deg: [-5.0, 5.0]       # from the crab that tracks the runway's axis
    weight_lb: [1900, 2550]
    excitation.amplitude_scale: [0.5, 1.5]
  choices:
    camera:
      - {width_px: 320, height_px: 240}
      - {width_px: 640, height_px: 480}
      - {width_px: 1920, height_px: 1440}
    wind.turbulence:
      - {enabled: false}
      - {enabled: true, severity: 1, wind_at_20ft_mps: 2.0}
