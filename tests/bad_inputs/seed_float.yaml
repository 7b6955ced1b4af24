extends: ../../scenarios/smoke-paper-mpc.yaml
seed: 1.5
