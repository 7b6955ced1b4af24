# The paper's §VII point on JSBSim's c172p: 250 m out on the 1:9 slope, 36 m/s TAS,
# 5 m/s headwind, 2405 lb, 640x480 camera at 32x24 deg and 50 fps, flown to a landing
# on the camera alone by the defaults: the landing MPC (stage costs on the
# slope error, flight path, pitch rate and elevator rate; soft field-of-view, pitch and
# flight-path bands; a fixed 2-s plan), the exp_sink flare on the vision height bound,
# and trim until the runway is first measured. headwind5-paper-mpc is the same point
# under the paper's MPC and held elevator; headwind5-paper adds every other paper choice.
# The camera paints the sky: the horizon bounds the bank in every frame, so that the flare's
# height bound never rests on its 3-deg hypothesis where the aircraft banks further (paper
# mode's camera sees the runway only, as the paper's).
extends: base.yaml
name: headwind5
camera:
  horizon: true
wind:
  headwind_mps: 5.0
