# JSBSim's stock c172p with the reduced-order prior identified for a powered, stabilized
# approach (plant.power: trim at 40 m/s on headwind5's slope) instead of the power-off glide:
#   python scripts/identify_linear_model.py --set plant.power=trim --set start.airspeed_mps=40
# (R^2 0.967 on the theta_v row, 0.967 on the q row; 300 frames). Every other key is c172p's.
name: c172p-approach
jsbsim_model: c172p
linear_model:
  # t_f and C_w are the scenario's (LinearPlant recomputes them)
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
