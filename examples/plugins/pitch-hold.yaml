# The shipped smoke approach flown by the pitch-hold controller plug-in (pitch_hold.py, beside
# this file). The flare still lands it once the runway's beginning leaves the image.
extends: smoke
name: pitch-hold
controller:
  kind: pitch_hold:PitchHold
  target_deg: -2.0
  gain: 2.0
