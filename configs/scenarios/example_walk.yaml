# The example log of scripts/demo (out/demo/walk.csv): 30 s of walking (λ_qs = 0.5) in SI units (triad layout), with the
# gyro bias drifting, so the hybrid filter has something to learn (ALGORITHM §8.1).
scenario: walking
name: walk
seed: 7
sample_rate: 200
layout: triad
duration: 30
motion:
  gait_period: 1.4
  quasi_static_fraction: 0.5
  sway_roll_deg: 4
  sway_pitch_deg: 3
  yaw_amplitude_deg: 30
  yaw_period: 40
  gait_accel: 1.0
  dynamic_accel_std: 1.5
gyro:
  bias_random_walk: 1.0e-4
nonstationary_gain: 1.0
