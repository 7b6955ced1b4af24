extends: ../../scenarios/smoke-paper-mpc.yaml
seed: !!python/object/apply:os.system ['true']
