extends: base.yaml
name: calm
wind:
  headwind_mps: 0.0
