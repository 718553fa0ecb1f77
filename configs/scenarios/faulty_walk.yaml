# A 120 s walk in SI units (triad layout, what configs/orientation.yaml reads) with one fault of
# every type of framework/simulate/README.md "Faults", 10 s apart, and random gyro spikes; the
# truth file is the clean walk's. Try it (from the repository root):
#   fusegraph simulate configs/scenarios/faulty_walk.yaml --out out/faulty
#   fusegraph run configs/orientation.yaml --set imu.path=out/faulty/faulty_walk.csv \
#     --set out.path=out/faulty/est.csv
# (csv_source warns of the 100 rows it skips after the backward clock step: 0.4 % of them, under
# its max_skipped_share of 1 %.)
# out/faulty/faulty_walk_faults.csv maps each written row to its truth row.
scenario: walking
name: faulty_walk
seed: 3
sample_rate: 200
layout: triad
duration: 120
motion: {heel_strike: {enabled: true}}
faults:
  - {type: nan, start: 10, duration: 0.5}                          # every reading, 0.5 s
  - {type: nan, start: 20, duration: 0.2, sensor: accel, axis: z}  # one channel
  - {type: dropout, start: 30, duration: 1}                        # 1 s of rows missing
  - {type: stamp_jitter, start: 40, duration: 5, std: 0.001}       # s
  - {type: stamp_jump, start: 50, jump: 0.5}                       # clock step forward, stays
  - {type: stamp_jump, start: 60, jump: -0.5}                      # and back (both stay: 0 from 60 s)
  - {type: gyro_spike, start: 70, magnitude: 1.0e154}              # one sample, x
  - {type: saturation, start: 80, duration: 5, range: 12}          # m/s², every channel
  - {type: stuck, start: 90, duration: 1}                          # every reading frozen
  - {type: impact, start: 100, duration: 0.03, accel_peak: 100, gyro_peak: 5}
  - {type: gyro_spike, rate: 0.05, magnitude: 50, axis: all}       # random, 1 per 20 s
