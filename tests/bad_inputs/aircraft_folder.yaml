extends: ../../scenarios/smoke.yaml
aircraft: ./
