extends: ../../scenarios/smoke-paper-mpc.yaml
estimator: {window: true}
