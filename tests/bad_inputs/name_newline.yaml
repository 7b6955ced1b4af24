extends: ../../scenarios/smoke-paper-mpc.yaml
name: "a\nb"
