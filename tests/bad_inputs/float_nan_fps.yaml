extends: ../../scenarios/smoke.yaml
camera: {fps: .nan}
