# The smoke approach (the shipped defaults from 200 m) with the basic estimator: least
# squares on the interval centres, without the quantized method's interval constraints.
# Its fit is a contraction of its inputs, so a run of it agrees with another processor's
# to rounding all the way to touchdown (the tests' golden run of the whole closed loop).
extends: smoke.yaml
name: smoke-basic
estimator:
  kind: basic
