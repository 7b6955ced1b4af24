extends: ../../scenarios/smoke-paper-mpc.yaml
sim: {dt_s: 1.0e-9}
