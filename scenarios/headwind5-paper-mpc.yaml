# headwind5 under the paper's MPC (§VI: input-change cost, terminal constraint, the
# receding horizon shrunk to the frames left) with the elevator held after
# disengagement (no flare), the phases timed from t = 0, and the harness's own
# estimator and camera model (weighted residuals, lever arm, ground effect: README,
# "Paper mode"). It was headwind5 until the landing controller became the default;
# the sweeps that study the paper's controller (envelope, ablation's JSBSim arm through
# headwind5-paper, wind-resolution, theta0-guard, faults, window-*, beyond-paper)
# and smoke, linear-headwind5 build on it.
extends: base.yaml
name: headwind5-paper-mpc
wind:
  headwind_mps: 5.0
start:
  wait_for_runway: false
controller:
  kind: paper_mpc
flare:
  kind: none
