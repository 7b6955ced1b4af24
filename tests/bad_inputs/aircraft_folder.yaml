extends: ../../scenarios/smoke-paper-mpc.yaml
aircraft: ./
