extends: ../../scenarios/smoke.yaml
seed: !custom 3
