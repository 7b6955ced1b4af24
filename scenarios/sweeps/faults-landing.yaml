# headwind5 (the defaults: the landing MPC and the exp_sink flare, quantized estimator)
# under the faults of faults.yaml, which flies them under the paper's MPC: interval
# containment (interval_violations, detected_frames, the flare's height bound included)
# and whether the landing survives each. README, "Faults and bad input".
name: faults-landing
base: ../headwind5.yaml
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
