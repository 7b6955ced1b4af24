# Both axes on the camera alone in the c172p's maximum demonstrated crosswind: 7.7 m/s (15 kt)
# straight across the runway from the right, no headwind, headwind5's point otherwise (250 m
# out on the 1:9 slope, 36 m/s, 2405 lb, power off). The lateral controller `vision` flies the
# centre line from the image's bank, heading and offset bounds, crabbed into the wind (12 deg
# of heading), and decrabs just before the wheels touch; the start is stabilized in the crab.
# The camera sees 50x38.6 deg: with headwind5's 32x24 deg the runway's beginning leaves the
# image's side at about 180 m in a 12-deg crab, and the flare would start 20 m up.
# Where it stands (docs/lateral.md): the decrab is marginal and processor-dependent. With the
# horizon (headwind5's camera) this point ends side_load at 1.03 m/s across the nose (the limit
# is 1) on the machine that flew results/lateral/, and 3 of its 9 neighbours land
# (scenarios/sweeps/crosswind-family.yaml).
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
