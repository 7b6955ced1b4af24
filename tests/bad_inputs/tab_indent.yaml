extends: ../../scenarios/smoke-paper-mpc.yaml
wind:
	headwind_mps: 1
