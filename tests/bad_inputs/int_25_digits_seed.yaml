extends: ../../scenarios/smoke-paper-mpc.yaml
seed: 1111111111111111111111111
