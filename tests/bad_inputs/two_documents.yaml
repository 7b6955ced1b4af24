extends: ../../scenarios/smoke.yaml
---
seed: 2
