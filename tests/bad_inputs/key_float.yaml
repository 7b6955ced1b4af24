extends: ../../scenarios/smoke.yaml
camera: {1.5: 3}
