# The shipped smoke approach with an estimator plug-in (centre_estimator.py, beside this file).
extends: smoke
name: late-basic
estimator:
  kind: centre_estimator:LateBasic
  skip_frames: 10
