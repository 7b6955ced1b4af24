extends: ../../scenarios/smoke.yaml
wind: {gusts: &g [*g]}
