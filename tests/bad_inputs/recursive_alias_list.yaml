extends: ../../scenarios/smoke-paper-mpc.yaml
wind: {gusts: &g [*g]}
