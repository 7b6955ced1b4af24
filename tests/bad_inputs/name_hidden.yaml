extends: ../../scenarios/smoke.yaml
name: .hidden
