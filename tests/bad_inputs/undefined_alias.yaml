extends: ../../scenarios/smoke-paper-mpc.yaml
seed: *nope
