extends: ../../scenarios/smoke-paper-mpc.yaml
camera: {fps: .nan}
