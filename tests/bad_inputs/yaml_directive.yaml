%YAML 9.9
---
seed: 1
