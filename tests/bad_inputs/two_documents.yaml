extends: ../../scenarios/smoke-paper-mpc.yaml
---
seed: 2
