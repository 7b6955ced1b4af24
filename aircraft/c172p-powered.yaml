# JSBSim's stock c172p with the reduced-order prior identified for a powered, stabilized
# approach at headwind5's own point (plant.power: trim, 36 m/s, 5 m/s headwind, 2405 lb)
# instead of the power-off glide:
#   python scripts/identify_linear_model.py --set plant.power=trim
# (R^2 0.938 on the theta_v row, 0.973 on the q row; 300 frames). Every other key is
# c172p's. c172p-approach is the same identification at 40 m/s.
name: c172p-powered
jsbsim_model: c172p
linear_model:
  # t_f and C_w are the scenario's (LinearPlant recomputes them)
  t_f: 8.11414
  C_v_to_v: 2.21613
  C_v_to_q: 17.9593
  C_theta_to_v: 2.04321
  theta_0: 0.018076
  C_theta_to_q: -19.9669
  C_q_to_q: -3.11149
  C_de_to_q: -10.51
  delta_0: 0.0282046
  C_w: 719.982
