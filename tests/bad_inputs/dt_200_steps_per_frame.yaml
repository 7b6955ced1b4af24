extends: ../../scenarios/smoke-paper-mpc.yaml
sim: {dt_s: 0.0001}
