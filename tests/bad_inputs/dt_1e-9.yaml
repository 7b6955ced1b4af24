extends: ../../scenarios/smoke.yaml
sim: {dt_s: 1.0e-9}
