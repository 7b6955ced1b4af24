extends: ../../scenarios/smoke-paper-mpc.yaml
name: .hidden
