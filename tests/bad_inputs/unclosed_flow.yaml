extends: ../../scenarios/smoke.yaml
wind: {headwind_mps: 1
