extends: ../../scenarios/smoke-paper-mpc.yaml
wind: {yes: 1}
