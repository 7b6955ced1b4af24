extends: ../../scenarios/smoke.yaml
1: 2
