extends: ../../scenarios/smoke.yaml
name: "a\nb"
