// Node `attitude_smoother`: offline 6D attitude over a whole recording, the forward–backward
// smoother of attitude_smoother.hpp (equations in README.md). configs/orientation_offline.yaml.
//
// An offline node (Node::passes() = 2): in the first pass it buffers every sample; before the
// second it runs the four filter passes; in the second it emits sample k's smoothed estimate at
// step k, so that a csv_sink writes one row per input row as for the online filter. The inputs
// must be replayed identically (the graph resets the upstream nodes and rewinds the source);
// a differing stamp in the second pass is an error.
//
// Inputs:   gyro        vector3          rad/s, body rate; its stamps are the clock
//           accel       vector3          m/s², specific force
//           qri         flag             optional: quasi-static evidence (gravity_monitor)
// Outputs:  quaternion  quaternion       sensor→ENU, w ≥ 0
//           euler       euler            ZYX roll, pitch, yaw (rad)
//           gyro_bias   vector3          smoothed bias b̂_s, rad/s
//           gravity     vector3          the zero-phase low-passed specific force in the gyro
//                                        frame (S3), m/s²: its direction is the inclination
// Parameters: those of attitude_filter (one reader, attitude_params.hpp), listed in README.md.
// Memory: AttitudeSmoother::kBytesPerSample per sample, reported in the run summary.
#pragma once

#include <cstdint>
#include <vector>

#include "attitude_params.hpp"
#include "attitude_smoother.hpp"
#include "fusegraph/math/sample_clock.hpp"
#include "fusegraph/node.hpp"

namespace fusegraph::attitude {

class AttitudeSmootherNode final : public Node {
 public:
  void configure(const Params& p, Ports& ports) override;
  void reset() override;
  void step(const Tick& tick) override;
  void report(Report& r) const override;
  int passes() const override { return 2; }
  void begin_pass(int pass) override;

 private:
  void buffer(const Tick& tick);
  void emit(const Tick& tick);

  AttitudeFilterParams params_;
  AttitudeSmoother smoother_;
  SampleClock clock_;
  int pass_ = 0;
  std::vector<std::int32_t> row_sample_;  // step index → buffered sample (−1: skipped)
  std::int64_t missing_gyro_ = 0, missing_accel_ = 0, rejected_ = 0;
  std::int64_t lost_run_ = 0;  // rows lost since the last buffered sample (stamps, Tick::dropped)
  AttitudePorts ports_;
  OutputPort<3> bias_out_, gravity_out_;
};

}  // namespace fusegraph::attitude
