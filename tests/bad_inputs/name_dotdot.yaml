extends: ../../scenarios/smoke.yaml
name: ..
