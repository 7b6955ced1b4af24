extends: ../../scenarios/smoke.yaml
seed: 1111111111111111111111111
