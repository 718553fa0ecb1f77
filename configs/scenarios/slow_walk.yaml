# Slow walk: long quasi-static phases (λ_qs = 0.6), moderate dynamics, no impacts (ALGORITHM §8.1).
scenario: walking
name: slow_walk
seed: 1
sample_rate: 200
layout: seed4
duration: 300
motion:
  gait_period: 1.8          # s
  period_jitter: 0.05
  quasi_static_fraction: 0.6
  sway_roll_deg: 3
  sway_pitch_deg: 2
  yaw_amplitude_deg: 30
  yaw_period: 60
  gait_accel: 0.8           # m/s²
  dynamic_accel_std: 1.0    # m/s²
gyro:
  bias_random_walk: 1.0e-4
nonstationary_gain: 1.0     # ρ: noise × 2 in dynamic phases
