extends: ../../scenarios/smoke-paper-mpc.yaml
aircraft: /dev/zero
