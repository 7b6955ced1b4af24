extends: ../../scenarios/smoke-paper-mpc.yaml
name: /tmp/x
