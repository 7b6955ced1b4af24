extends: ../../scenarios/smoke-paper-mpc.yaml
wind: {gusts: {t_s: 1}}
