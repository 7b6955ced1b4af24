extends: ../../scenarios/smoke-paper-mpc.yaml
? {a: 1}
: 3
