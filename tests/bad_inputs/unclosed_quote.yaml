extends: ../../scenarios/smoke-paper-mpc.yaml
name: "abc
