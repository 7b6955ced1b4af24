extends: ../../scenarios/smoke.yaml
name: my run
