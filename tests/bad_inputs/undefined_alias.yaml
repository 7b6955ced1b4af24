extends: ../../scenarios/smoke.yaml
seed: *nope
