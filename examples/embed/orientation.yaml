# configs/orientation.yaml for a host program: the csv_source is replaced by an `input` node
# whose ports the host sets each cycle, and the csv_sink is gone (the host reads
# attitude.quaternion and attitude.gyro_bias after each step). Same nodes, same defaults, so
# the same numbers as `fusegraph run configs/orientation.yaml` on the same samples.
nodes:
  imu:
    type: input
    params:
      outputs:
        gyro:  {type: vector3}   # rad/s
        accel: {type: vector3}   # m/s², specific force, +g up at rest
  monitor: {type: gravity_monitor}
  attitude: {type: attitude_filter}
connections:
  - imu.accel -> monitor.accel
  - imu.gyro -> monitor.gyro
  - imu.gyro -> attitude.gyro
  - imu.accel -> attitude.accel
  - monitor.qri -> attitude.qri
