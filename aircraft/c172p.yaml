# JSBSim's stock c172p (shipped inside the jsbsim package), as flown by the harness.
name: c172p
jsbsim_model: c172p
# Camera at the nose, on the body's longitudinal axis: metres ahead of / above the CG.
camera_offset_x_m: 1.9
camera_offset_z_m: 0.0
# fcs/elevator-cmd-norm -1 -> -28 deg, +1 -> +23 deg (fcs/elevator-pos-deg);
# positive = trailing edge down = nose down.
elevator_min_deg: -28.0
elevator_max_deg: 23.0
# inertia/empty-weight-lbs and the default fuel load (propulsion/total-fuel-lbs).
empty_weight_lb: 1500.0
fuel_lb: 200.0
# inertia/pointmass-weight-lbs[i] stations (pilot, co-pilot) share the load above empty + fuel.
load_stations: [0, 1]
min_weight_lb: 1880.0
max_weight_lb: 2600.0
cg_height_on_ground_m: 1.5
# main gear (c172p.xml contact units 1-2, x = 58.2 in) ahead of the CG (x = 41.0 in), body x; the flare's gear height
main_gear_x_m: -0.437
# each main wheel 43 in from the centre line (c172p.xml LEFT_MAIN / RIGHT_MAIN)
main_gear_half_track_m: 1.092
# Reduced-order model (§IV-B) identified against this airframe by
# scripts/identify_linear_model.py on headwind5 (6 s of elevator doublets; fit R^2
# 0.944 on the theta_v row, 0.984 on the q row). The linear plant takes its 8
# dynamic parameters from here; t_f and C_w follow from each scenario's geometry.
linear_model:
  t_f: 8.11414
  C_v_to_v: 1.46534
  C_v_to_q: 15.4033
  C_theta_to_v: 1.81655
  theta_0: 0.0328818
  C_theta_to_q: -18.0005
  C_q_to_q: -3.47621
  C_de_to_q: -9.53963
  delta_0: 0.0272345
  C_w: 719.982
