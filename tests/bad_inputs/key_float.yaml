extends: ../../scenarios/smoke-paper-mpc.yaml
camera: {1.5: 3}
