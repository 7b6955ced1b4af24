extends: ../../scenarios/smoke-paper-mpc.yaml
seed: 1
seed: 2
