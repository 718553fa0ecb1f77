# A robot standing still: small torso sway, no dynamic phases (every sample quasi-static).
# Gyro bias with its random walk, no temperature change. `fusegraph simulate standing.yaml`
scenario: walking
name: standing
seed: 1
sample_rate: 200        # Hz
layout: seed4           # four accelerometer and four gyro channels, raw volts (ALGORITHM §2.1)
duration: 120           # s
motion:
  gait_period: 4.0      # s, period of the balance sway
  quasi_static_fraction: 1.0
  sway_roll_deg: 0.5
  sway_pitch_deg: 0.5
  slow_tilt_deg: 0.5
  yaw_amplitude_deg: 2
  micro_accel: 0.01     # m/s²
gyro:
  bias_initial: [0.02, -0.015, 0.01]   # rad/s
  bias_random_walk: 1.0e-4             # rad/s/√s
