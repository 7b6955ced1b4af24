# The scenario every shipped scenario extends: every key at the default declared with its
# setting in the code (`harness keys` lists them with units and bounds), so that the
# defaults are said once.
name: base
