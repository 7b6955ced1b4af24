extends: ../../scenarios/smoke.yaml
name: [a]
