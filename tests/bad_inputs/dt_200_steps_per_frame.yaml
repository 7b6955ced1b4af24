extends: ../../scenarios/smoke.yaml
sim: {dt_s: 0.0001}
