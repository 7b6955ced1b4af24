extends: ../../scenarios/smoke.yaml
estimator: {window: true}
