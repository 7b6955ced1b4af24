# The crosswind scenario's point at every crosswind from -7.7 to 7.7 m/s (from the right
# positive), both axes on the camera alone: how far the shipped crosswind landing carries to
# its neighbours. The true-state reference of the same nine crosswinds is
# results/lateral/reference-crosswind.json (scripts/lateral_reference.py).
# 9 runs of about 10 s each: `make lateral` flies it into results/lateral/crosswind-family/.
base: ../crosswind.yaml
name: crosswind-family
grid:
  wind.crosswind_mps: [-7.7, -6.0, -4.0, -2.0, 0.0, 2.0, 4.0, 6.0, 7.7]
# added on the command line (harness sweep --set / --where)
set:
  camera.horizon: false
