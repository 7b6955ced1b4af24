extends: ../../scenarios/smoke.yaml
excitation: &x {steps: [*x]}
