extends: ../../scenarios/smoke.yaml
wind: {gusts: {t_s: 1}}
