# The landing envelope grown to what a stabilized, powered approach can reach: headwind5's
# landing controller with plant.power: trim (the throttle, with flaps where needed, that holds
# the start airspeed, 40 m/s, on the slope), starts out to 3,000 m, weights over the c172p's range,
# winds from a 5 m/s tailwind to a 10 m/s headwind. 100 points drawn by a Latin hypercube,
# each flown with the quantized estimator and with the oracle; `envelope-landing` stays the
# power-off baseline on its own points. The true-state reference at every point, power on
# and off, without flying the sweep:
#   python scripts/reference_flight.py plan scenarios/sweeps/envelope-approach-power.yaml
#   python scripts/reference_flight.py plan scenarios/sweeps/envelope-approach-power.yaml --set plant.power=idle
# 200 runs of up to 120 s: `make sweep SWEEP=envelope-approach-power ARGS="--workers 2"`.
base: ../headwind5.yaml
name: envelope-approach-power
grid:
  plant.power: [trim]
  # 40 m/s (78 kt): on the front side of the c172p's power curve, where a constant throttle
  # holds the airspeed under a pitch-for-path pilot (at 36 m/s it decays on long approaches)
  start.airspeed_mps: [40.0]
  # the estimator's offline prior identified for this approach (power on, 40 m/s)
  aircraft: [c172p-approach]
  estimator.kind: [quantized, oracle]
  # 3,000 m against a 10 m/s headwind takes about 115 s to the threshold
  stop.max_time_s: [150.0]
samples:
  n: 100
  method: lhs
  ranges:
    wind.headwind_mps: [-5.0, 10.0]      # a 5 m/s tailwind to a 10 m/s headwind
    start.distance_m: [150, 3000]        # integers: whole metres
    weight_lb: [1880, 2600]              # aircraft.min_weight_lb to aircraft.max_weight_lb
    excitation.amplitude_scale: [0.5, 1.5]
  choices:
    # width and height together: the field of view stays 32x24 deg
    camera:
      - {width_px: 320, height_px: 240}
      - {width_px: 640, height_px: 480}
      - {width_px: 1920, height_px: 1440}
    # light turbulence on or off (its gusts follow the run's seed)
    wind.turbulence:
      - {enabled: false}
      - {enabled: true, severity: 1, wind_at_20ft_mps: 2.0}
