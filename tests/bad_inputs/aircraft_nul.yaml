extends: ../../scenarios/smoke-paper-mpc.yaml
aircraft: "c172\0p"
