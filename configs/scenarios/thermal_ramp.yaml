# Walking while the IMU warms up by 10 °C (exponential self-heating): the gyro bias follows the
# uncalibrated thermal drift c_T·(T − T_ref), the channels their calibrated β terms (claim C3).
scenario: walking
name: thermal_ramp
seed: 1
sample_rate: 200
layout: seed4
duration: 300
motion:
  gait_period: 1.2
  quasi_static_fraction: 0.4
temperature:
  start: 20             # °C
  ramp: 10              # °C over the run
  time_constant: 100    # s, exponential warm-up
  reference: 25
gyro:
  bias_random_walk: 5.0e-5
  bias_thermal: [4.0e-4, -3.0e-4, 2.0e-4]   # rad/s/°C
