# Four short runs for CI: 2 headwinds x 2 estimators on the paper MPC's 200 m approach (smoke-paper-mpc).
# Seeds are derived from the sweep name and each point's overrides.
base: ../smoke-paper-mpc.yaml
name: smoke-sweep
grid:
  wind.headwind_mps: [0.0, 5.0]
  estimator.kind: [quantized, basic]
