extends: ../../scenarios/smoke-paper-mpc.yaml
wind: {<<: 5}
