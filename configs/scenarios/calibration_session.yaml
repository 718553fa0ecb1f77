# A static multi-pose calibration session (ALGORITHM §3.1): 30 s still, then 12 poses per
# temperature (the six faces and six random ones) held 3 s each with 2 s rotations between them,
# at 10, 25 and 40 °C with a 10 s soak between blocks. The true k, α, β go to
# calibration_session_calibration.yaml for the calibration tests (issue 4).
scenario: calibration_session
name: calibration_session
seed: 1
sample_rate: 200
layout: seed4
session:
  initial_static: 30
  hold: 3
  rotation_time: 2
  soak: 10
  poses_per_temperature: 12
  temperatures: [10, 25, 40]
  rotation_accel: 0.3
temperature:
  reference: 25
gyro:
  noise_std: 1.75e-3
  bias_initial: [0, 0, 0]   # the gyro offsets are the channel α (and β) alone
  bias_random_walk: 0
  bias_thermal: [0, 0, 0]
accel:
  noise_std: 0.0147
nonstationary_gain: 0
