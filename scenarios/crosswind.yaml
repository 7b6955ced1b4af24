# Both axes on the camera alone in the c172p's maximum demonstrated crosswind: 7.7 m/s (15 kt)
# straight across the runway from the right, no headwind, headwind5's point otherwise (250 m
# out on the 1:9 slope, 36 m/s, 2405 lb, power off). The lateral controller `vision` flies the
# centre line from the image's bank, heading and offset bounds, crabbed into the wind (12 deg
# of heading), and decrabs just before the wheels touch; the start is stabilized in the crab.
# The camera sees 50x38.6 deg: with headwind5's 32x24 deg the runway's beginning leaves the
# image's side at about 180 m in a 12-deg crab, and the flare would start 20 m up.
# Where it stands (docs/lateral.md): the decrab is marginal. This point landed on one processor
# and ends side_load on another (the nose still 6 deg off the axis at contact), and most of its
# neighbours at other crosswinds do not land (scenarios/sweeps/crosswind-family.yaml: 3 of 9).
extends: headwind5.yaml
name: crosswind
wind:
  headwind_mps: 0.0
  crosswind_mps: 7.7
camera:
  hfov_deg: 50.0
  vfov_deg: 38.58
lateral:
  kind: vision
