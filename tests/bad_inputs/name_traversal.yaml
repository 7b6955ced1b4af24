extends: ../../scenarios/smoke.yaml
name: ../../../../tmp/x
