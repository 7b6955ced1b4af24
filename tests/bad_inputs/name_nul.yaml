extends: ../../scenarios/smoke-paper-mpc.yaml
name: "a\0b"
