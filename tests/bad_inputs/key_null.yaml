extends: ../../scenarios/smoke-paper-mpc.yaml
~: 2
