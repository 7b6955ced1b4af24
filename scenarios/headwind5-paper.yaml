# headwind5 with every one of the paper's own choices (paper mode): the
# paper's MPC of headwind5-paper-mpc, and
# the unweighted cost of eq. (4), theta from the two rows w_b' and w_e of eq. (13),
# a hard terminal constraint and a fixed horizon H = 150, the camera at the CG
# (eq. 12 has no lever arm), no ground effect (§VII: "We did not simulate ground
# effect"), a power-off glide (§IV: "There is no thrust"; plant.power: idle) and the elevator
# held after disengagement (no flare).
extends: headwind5-paper-mpc.yaml
name: headwind5-paper
aircraft: c172p-cg
plant:
  kind: jsbsim
  ground_effect: false
  power: idle
measurement:
  theta_rows: two
estimator:
  weighting: none
controller:
  kind: paper_mpc
  terminal: hard
  horizon: 150
  horizon_shrink: false
flare:
  kind: none
