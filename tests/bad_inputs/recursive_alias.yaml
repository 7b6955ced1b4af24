extends: ../../scenarios/smoke-paper-mpc.yaml
excitation: &x {steps: [*x]}
