extends: ../../scenarios/smoke.yaml
seed: !!python/object/apply:os.system ['true']
