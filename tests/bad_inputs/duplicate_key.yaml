extends: ../../scenarios/smoke.yaml
seed: 1
seed: 2
