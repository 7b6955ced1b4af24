extends: ../../scenarios/smoke.yaml
~: 2
