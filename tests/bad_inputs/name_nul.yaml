extends: ../../scenarios/smoke.yaml
name: "a\0b"
