extends: ../../scenarios/smoke-paper-mpc.yaml
? [1, 2]
: 3
