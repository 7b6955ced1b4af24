extends: ../../scenarios/smoke-paper-mpc.yaml
name: café
