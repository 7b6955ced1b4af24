extends: ../../scenarios/smoke.yaml
? {a: 1}
: 3
