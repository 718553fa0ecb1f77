# The hybrid filter with the real-data lessons of ALGORITHM §13 (not seed-faithful; compare with
# configs/hybrid.yaml, which is): noise levels, gyro bias, tilt and FOAW band from the first
# second at rest (§13.1), exact attitude propagation (§13.2), gyro gate and vector test against
# false quasi-static accepts (§13.3), body-frame gyro-bias drift filter (§13.4), no forgetting
# (§13.5: the seed's forgetting hurt on every real trial). Needs a log that starts at rest.
# On the 15 BROAD trials (6D, mean inclination RMSE, one parameter set, rate 285.714 Hz):
# this config 3.3°, configs/hybrid.yaml 10.6°, configs/standard_kf.yaml 8.9° (see the report
# of issue 3). No sample rate to set: every node takes its time from the stamps (jitter, drops
# and gaps included; window_s is the FOAW window cap as a duration).
# Makes its input (from the repository root): fusegraph simulate configs/scenarios/example_walk.yaml --out out/demo
# Fault guards (issue 13 item 3; plugin READMEs): the monitor's stuck_s takes 0.1 s of
# bit-identical readings as a frozen sensor (not quasi-static, its end re-acquires), and F2 refuses
# an update with NIS over χ²₂'s 1e-4 tail (18.4) or a bias beyond 5 °/s (0.0873 rad/s). Without
# them a stuck second was learnt as a 0.38 rad/s bias and the estimate turned for the rest of the
# run. On BROAD they lower six trials (27: 3.05° → 2.94°) and change no other (mean 2.058° →
# 2.050°).
nodes:
  imu:
    type: csv_source
    params:
      path: ../out/demo/walk.csv    # made by scripts/demo (fusegraph simulate configs/scenarios/example_walk.yaml)
      outputs:
        gyro:  {type: vector3, columns: [gx, gy, gz]}
        accel: {type: vector3, columns: [ax, ay, az]}
  monitor:
    type: gravity_monitor
    params: {init_from_rest_s: 1.0, sigma_qs: 0.1, kappa: 3.0, debounce_s: 0.05,
             gyro_gate: 1.5, vector_test: true, stuck_s: 0.1}
  hybrid:
    type: hybrid_filter
    params: {init_from_rest_s: 1.0, propagation: exact, drift_state: body_bias,
             forgetting: none, window_s: 0.5, fit: best,
             drift_nis_max: 18.4, drift_bias_max: 0.0873}
  out:
    type: csv_sink
    params:
      path: ../out/hybrid_robust.csv
      inputs: [euler, quaternion, gyro_bias, qri, gamma_theta, gamma_d, nis]
connections:
  - imu.accel -> monitor.accel
  - imu.gyro -> monitor.gyro
  - imu.gyro -> hybrid.gyro
  - imu.accel -> hybrid.accel
  - monitor.qri -> hybrid.qri
  - monitor.gamma_f -> hybrid.gamma_f
  - hybrid.euler -> out.euler
  - hybrid.quaternion -> out.quaternion
  - hybrid.gyro_bias -> out.gyro_bias
  - monitor.qri -> out.qri
  - hybrid.gamma_theta -> out.gamma_theta
  - hybrid.gamma_d -> out.gamma_d
  - hybrid.nis -> out.nis
