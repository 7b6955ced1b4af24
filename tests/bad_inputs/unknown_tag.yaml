extends: ../../scenarios/smoke-paper-mpc.yaml
seed: !custom 3
