# headwind5 flown to a landing on the camera alone (issue #16): the landing MPC
# (stage costs on the slope error, flight path, pitch rate and elevator rate,
# soft field-of-view, pitch and flight-path bands, fixed 2-s plan) and the
# exp_sink flare on the vision height bound. The paper's MPC and held elevator
# stay the defaults (headwind5 is the reproduction).
extends: headwind5.yaml
name: headwind5-landing
controller:
  kind: landing_mpc
flare:
  kind: exp_sink
# a start beyond the camera's range holds trim until the runway is first measured (the
# envelope's 320x240 far starts); headwind5 itself measures it from the first frame
start:
  wait_for_runway: true
