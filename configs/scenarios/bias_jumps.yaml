# Walking with gyro bias jumps inside the dynamic phases: the non-stationary perturbation Δ of
# ALGORITHM §6.4, for the forgetting-factor experiment (claim C7).
scenario: walking
name: bias_jumps
seed: 1
sample_rate: 200
layout: seed4
duration: 300
motion:
  gait_period: 1.2
  period_jitter: 0.05
  quasi_static_fraction: 0.4
gyro:
  bias_random_walk: 1.0e-4
  bias_jump_rate: 0.05      # jumps per second of dynamic motion (≈ 6 in the run)
  bias_jump_std: 0.02       # rad/s per axis
nonstationary_gain: 1.0
