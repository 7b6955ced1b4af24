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
wing_leveler:
  roll_p: 2.0
  roll_d: 0.5
  heading_p: 1.0
  yaw_rate_d: 0.5
