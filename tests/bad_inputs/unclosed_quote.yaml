extends: ../../scenarios/smoke.yaml
name: "abc
