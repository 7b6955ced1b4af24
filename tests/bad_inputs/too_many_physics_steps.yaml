extends: ../../scenarios/smoke-paper-mpc.yaml
sim: {dt_s: 0.001}
stop: {max_time_s: 3600}
