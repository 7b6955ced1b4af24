# The paper's §VII run on JSBSim's c172p: 250 m out on the 1:9 slope, 36 m/s TAS,
# 5 m/s headwind, 2405 lb, 640x480 camera at 32x24 deg and 50 fps.
extends: base.yaml
name: headwind5
wind:
  headwind_mps: 5.0
