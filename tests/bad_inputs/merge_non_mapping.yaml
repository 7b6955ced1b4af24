extends: ../../scenarios/smoke.yaml
wind: {<<: 5}
