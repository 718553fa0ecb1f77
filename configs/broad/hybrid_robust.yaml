# Needs the development data: ../shared/data/broad beside the repository (BROAD, 285.714 Hz).
# BROAD (../shared/data/broad, 285.714 Hz, scripts/experiments): configs/hybrid_robust.yaml on BROAD (rest
# initialisation, exact propagation, gyro gate + vector test, body-bias F2, no forgetting); time from the
# stamps. window_s: 0.35 is the 100-sample FOAW window these trials always had.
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
      path: ../../../shared/data/broad/16_undisturbed_fast_translation_B.csv.gz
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
             forgetting: none, window_s: 0.35, fit: best,
             drift_nis_max: 18.4, drift_bias_max: 0.0873}
  out:
    type: csv_sink
    params:
      path: ../../out/broad/hybrid_robust.csv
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
