extends: ../../scenarios/smoke.yaml
name: café
