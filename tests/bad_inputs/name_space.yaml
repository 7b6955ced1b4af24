extends: ../../scenarios/smoke-paper-mpc.yaml
name: my run
