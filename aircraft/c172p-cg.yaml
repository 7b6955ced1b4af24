# JSBSim's stock c172p with the camera at the CG (the paper's eq. 12 has no lever
# arm): every other key is c172p's (the defaults of harness.config.AircraftConfig).
name: c172p-cg
jsbsim_model: c172p
camera_offset_x_m: 0.0
camera_offset_z_m: 0.0
