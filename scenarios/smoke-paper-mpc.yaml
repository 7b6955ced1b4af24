# The paper's MPC on a short approach: headwind5-paper-mpc from 200 m (about 6.5 s of flight). The
# MPC flies for only about 2.5 s before disengaging, so it uses a 2-s horizon
# (100 frames) to bring the aircraft onto the slope in time.
extends: headwind5-paper-mpc.yaml
name: smoke-paper-mpc
start:
  distance_m: 200.0
controller:
  horizon: 100
