extends: ../../scenarios/smoke.yaml
seed: 1.5
