extends: ../../scenarios/smoke.yaml
aircraft: "c172\0p"
