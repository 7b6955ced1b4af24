extends: ../../scenarios/smoke.yaml
wind: {yes: 1}
