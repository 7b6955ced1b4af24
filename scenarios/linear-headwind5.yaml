# The paper's first §VII run: headwind5's geometry on the reduced-order model
# with known parameters, so estimates can be checked against the truth, under the
# paper's MPC (headwind5-paper-mpc).
extends: headwind5-paper-mpc.yaml
name: linear-headwind5
plant:
  kind: linear
