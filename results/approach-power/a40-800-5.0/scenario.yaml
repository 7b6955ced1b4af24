name: headwind5
seed: 0
plant:
  kind: jsbsim
  ground_effect: true
  power: trim
  flaps_deg: 0.0
  throttle_close_s: 2.0
aircraft:
  name: c172p-approach
  jsbsim_model: c172p
  camera_offset_x_m: 1.9
  camera_offset_z_m: 0.0
  elevator_min_deg: -28.0
  elevator_max_deg: 23.0
  empty_weight_lb: 1500.0
  fuel_lb: 200.0
  load_stations:
  - 0
  - 1
  min_weight_lb: 1880.0
  max_weight_lb: 2600.0
  cg_height_on_ground_m: 1.5
  main_gear_x_m: -0.437
  wing_leveler:
    roll_p: 2.0
    roll_d: 0.5
    heading_p: 1.0
    yaw_rate_d: 0.5
  linear_model:
    t_f: 7.18681
    C_v_to_v: 2.35505
    C_v_to_q: 21.4538
    C_theta_to_v: 2.49108
    theta_0: -0.0134004
    C_theta_to_q: -23.3071
    C_q_to_q: -3.43724
    C_de_to_q: -12.4679
    delta_0: -0.02475
    C_w: 637.699
wind:
  headwind_mps: 5.0
  turbulence:
    enabled: false
    severity: 0
    wind_at_20ft_mps: 0.0
  gusts: []
start:
  distance_m: 800.0
  airspeed_mps: 40.0
  height_offset_m: 0.0
  pitch_deg: 0.0
  pitch_rate_degps: 0.0
  wait_for_runway: true
glide_slope:
  ratio: 9.0
weight_lb: 2405.0
camera:
  width_px: 640
  height_px: 480
  hfov_deg: 32.0
  vfov_deg: 24.0
  fps: 50.0
  kind: pinhole
detector:
  kind: interval
measurement:
  theta_rows: all
runway:
  width_m: 20.0
  length_m: 1000.0
  marker_distance_m: 200.0
  marker_depth_m: 4.0
  background_level: 0
  runway_level: 255
  marker_level: 128
estimator:
  kind: quantized
  start_s: 2.0
  period_frames: 1
  latency_frames: 0
  iterations: 2
  observability_index: 2
  window: all
  weighting: interval
  initial: null
controller:
  kind: landing_mpc
  engage_s: 3.0
  elevator_limit_deg: 12.0
  horizon: 100
  q_p: 32.0
  q_v: 1.0
  q_q: 0.1
  q_th: 0.3
  r_du: 200.0
  r_u: 0.0
  q_term: 0.0
  du_max_deg: 0.0
  p_time_s: 1.0
  p_time_tgo_frac: 0.0
  fov: true
  fov_margin_deg: 1.5
  fov_penalty: 1000.0
  fov_min_tgo_s: 0.3
  view_guard_gain: 3.0
  slope_guard_gain: 10.0
  slope_guard_deg: 0.5
  slope_guard_after_s: 2.0
  pitch_band: true
  pitch_min_deg: -4.0
  pitch_max_deg: 10.0
  theta_v_band_deg: 3.0
  path_coeff_min: 0.3
  path_coeff_max: 6.0
  path_fallback: hold
  pitch_guard: false
  theta0_min_deg: -5.0
  theta0_max_deg: 10.0
  move_block_frames: 1
  move_free_frames: 5
  soft_row_frames: 1
  formulation: sparse
  state_lag_frames: 0
  param_smoothing_s: 0.0
  state_smoothing_frames: 0
  kalman_theta_noise_deg: 0.05
  kalman_theta_p_noise_deg: 0.0005
  kalman_path_bias_deg: 1.0
flare:
  kind: exp_sink
  elevator_limit_deg: 20.0
  height_m: 6.0
  tau_s: 2.0
  touchdown_sink_mps: 0.3
  k_v: 6.0
  k_i: 3.0
  k_th: 2.5
  k_q: 0.3
  k_ith: 2.0
  theta_min_deg: -2.0
  theta_max_deg: 9.5
  hold_off_height_m: 1.5
  hold_off_pitch_deg: 5.0
  elevator_anti_windup: false
  alpha: 0.3
  beta: 0.03
  alpha_theta: 0.5
  beta_theta: 0.1
excitation:
  steps:
  - t_s: 0.0
    elevator_deg: 4.0
  - t_s: 0.6
    elevator_deg: 0.0
  - t_s: 1.2
    elevator_deg: 3.0
  - t_s: 1.8
    elevator_deg: -1.0
  - t_s: 2.4
    elevator_deg: 1.0
  amplitude_scale: 1.0
  random:
    enabled: false
    n_steps: 5
    duration_min_s: 0.4
    duration_max_s: 0.8
    first_min_deg: 3.0
    first_max_deg: 5.0
    elevator_min_deg: -2.0
    elevator_max_deg: 4.0
sim:
  dt_s: 0.01
stop:
  max_time_s: 150.0
  ground_time_s: 0.2
  crash_sink_mps: 5.0
  hard_landing_sink_mps: 2.6
  lost_frames: 50
  min_height_m: -1.0
faults:
  dropout_prob: 0.0
  dropout_burst_frames: 1
  salt_prob: 0.0
  noise_sigma: 0.0
  blur_px: 0.0
  occlusion_fraction: 0.0
  duplicate_prob: 0.0
  robust_detector: false
plugin_dirs: []
