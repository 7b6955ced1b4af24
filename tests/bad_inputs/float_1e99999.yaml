extends: ../../scenarios/smoke.yaml
camera: {fps: 1e99999}
