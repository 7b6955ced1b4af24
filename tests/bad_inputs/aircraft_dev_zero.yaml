extends: ../../scenarios/smoke.yaml
aircraft: /dev/zero
