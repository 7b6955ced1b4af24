# The paper's first §VII run: headwind5's geometry on the reduced-order model
# with known parameters, so estimates can be checked against the truth.
extends: headwind5.yaml
name: linear-headwind5
plant:
  kind: linear
