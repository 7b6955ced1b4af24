# headwind5-paper-mpc (the paper's MPC, quantized estimator) under each fault of the scenario's `faults:`
# section and JSBSim turbulence: interval containment (interval_violations,
# detected_frames) and the landing outcome. README's fault table.
name: faults
base: ../headwind5-paper-mpc.yaml
points:
  - {faults: {dropout_prob: 0.0}}
  - {faults: {dropout_prob: 0.02, dropout_burst_frames: 1}}
  - {faults: {dropout_prob: 0.02, dropout_burst_frames: 10}}
  - {faults: {duplicate_prob: 0.1}}
  - {faults: {salt_prob: 0.001}}
  - {faults: {salt_prob: 0.001, robust_detector: true}}
  - {faults: {noise_sigma: 5.0, robust_detector: true}}
  - {faults: {noise_sigma: 20.0, robust_detector: true}}
  - {faults: {blur_px: 0.7, robust_detector: true}}
  - {faults: {occlusion_fraction: 0.2}}
  - {wind: {turbulence: {enabled: true, severity: 2, wind_at_20ft_mps: 4.0}}}
  - {wind: {gusts: [{t_s: 4.0, magnitude_mps: 3.0, direction: up, ramp_s: 0.5, steady_s: 0.5}]}}
