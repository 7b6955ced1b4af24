# Defaults of every scenario; each key is documented in the README.
name: base
seed: 0
plant:
  kind: jsbsim
aircraft: c172p
wind:
  headwind_mps: 0.0
start:
  distance_m: 250.0
  airspeed_mps: 36.0
  height_offset_m: 0.0
  pitch_deg: 0.0
  pitch_rate_degps: 0.0
glide_slope:
  ratio: 9.0
weight_lb: 2405.0
camera:
  width_px: 640
  height_px: 480
  hfov_deg: 32.0
  vfov_deg: 24.0
  fps: 50.0
runway:
  width_m: 20.0
  length_m: 1000.0
  marker_distance_m: 200.0
  marker_depth_m: 4.0
estimator:
  kind: quantized
  start_s: 2.0
  iterations: 2
  window: all
controller:
  elevator_limit_deg: 12.0
  engage_s: 3.0
sim:
  dt_s: 0.01
stop:
  max_time_s: 60.0
