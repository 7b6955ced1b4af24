extends: ../../scenarios/smoke-paper-mpc.yaml
camera: {fps: 1e99999}
