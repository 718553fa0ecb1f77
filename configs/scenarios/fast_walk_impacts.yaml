# Fast walk with heel-strike impacts: short quasi-static phases (λ_qs = 0.3), strong dynamics,
# 10–30 m/s² pulses of 20 ms near the end of every swing (ALGORITHM §8.1, claim C1).
scenario: walking
name: fast_walk_impacts
seed: 1
sample_rate: 200
layout: seed4
duration: 300
motion:
  gait_period: 1.0
  period_jitter: 0.05
  quasi_static_fraction: 0.3
  sway_roll_deg: 5
  sway_pitch_deg: 4
  yaw_amplitude_deg: 45
  yaw_period: 40
  gait_accel: 2.0
  dynamic_accel_std: 2.0
  heel_strike: {enabled: true, min: 10, max: 30, duration: 0.02}
gyro:
  bias_random_walk: 1.0e-4
nonstationary_gain: 1.0
