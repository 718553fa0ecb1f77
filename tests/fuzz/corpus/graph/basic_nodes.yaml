# The sandbox's imu.csv through the basic nodes, a feedback loop and a sink.
nodes:
  imu:
    type: csv_source
    params:
      path: imu.csv
      outputs:
        gyro: {type: vector3, columns: [gx, gy, gz]}
        accel: {type: vector3, columns: [ax, ay, az]}
  scale: {type: gain, params: {k: [2.0, 0.5, 1e3], b: [0, 1, -1]}}
  total: {type: sum, params: {inputs: 2, signs: [1, -1]}}
  back: {type: delay}
  monitor: {type: gravity_monitor, params: {sigma_qs: 0.2, init_from_rest_s: 1.0}}
  window: {type: adaptive_window, params: {window_s: 0.2, init_from_rest_s: 1.0}}
  out: {type: csv_sink, params: {path: out.csv, inputs: [y, q, v]}}
connections:
  - imu.gyro -> scale.in
  - scale.out -> total.in0
  - back.out -> total.in1
  - total.out -> back.in
  - imu.accel -> monitor.accel
  - imu.gyro -> monitor.gyro
  - imu.accel -> window.accel
  - monitor.qri -> window.qri
  - total.out -> out.y
  - monitor.qri -> out.q
  - window.rate -> out.v
