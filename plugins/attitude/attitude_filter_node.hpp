// Node `attitude_filter`: online 6D attitude from a gyroscope and an accelerometer, the
// velocity-aided error-state Kalman filter of attitude_filter.hpp (equations in README.md).
// The recommended online orientation estimator (configs/orientation.yaml).
//
// Inputs:   gyro        vector3          rad/s, body rate; its stamps are the filter's clock
//           accel       vector3          m/s², specific force (+g up at rest)
//           qri         flag             optional: quasi-static evidence (gravity_monitor), used
//                                        to re-acquire the tilt after the start or a long gap
// Outputs:  quaternion  quaternion       sensor→ENU, w ≥ 0; valid from the first usable sample
//           euler       euler            ZYX roll, pitch, yaw (rad), from the quaternion
//           gyro_bias   vector3          b̂, rad/s
//           tilt_covariance covariance<2> of the world-frame tilt error (ε_x, ε_y), rad²
//           rest        flag             the rest detector's verdict (ZUPT and bias updates)
//           innovation  vector<2>        the pseudo-velocity v̂, m/s (invalid without update)
//           S           covariance<2>    its covariance, (m/s)²
//           nis         scalar           v̂ᵀ S⁻¹ v̂
// Time: dt from the gyro stamps (fusegraph::SampleClock); repeated, backward or non-finite
// stamps are skipped and counted; gaps are bridged by interpolating the rate, gaps longer than
// max_gap_s re-acquire the tilt. A skipped sample holds the previous estimate.
// Parameters (units, defaults): README.md and `fusegraph plugins attitude_filter`.
#pragma once

#include <cstdint>

#include "attitude_filter.hpp"
#include "attitude_params.hpp"
#include "fusegraph/innovation_outputs.hpp"
#include "fusegraph/math/sample_clock.hpp"
#include "fusegraph/node.hpp"

namespace fusegraph::attitude {

class AttitudeFilterNode final : public Node {
 public:
  void configure(const Params& p, Ports& ports) override;
  void reset() override;
  void step(const Tick& tick) override;
  void report(Report& r) const override;

 private:
  void publish(double t, bool updated);

  AttitudeFilterParams params_;
  AttitudeFilter filter_;
  SampleClock clock_;
  double pending_dt_ = 0.0;       // time of samples the filter rejected, carried to the next one
  std::int64_t skipped_run_ = 0;  // rows skipped for their stamps since the last accepted one
  std::int64_t samples_ = 0, updated_ = 0, propagated_ = 0, rejected_ = 0, missing_gyro_ = 0,
               missing_accel_ = 0, rest_samples_ = 0;
  AttitudePorts ports_;
  OutputPort<3> bias_out_;
  OutputPort<4> tilt_cov_out_;
  OutputPort<1> rest_out_;
  InnovationOutputs<2> innovation_;
};

}  // namespace fusegraph::attitude
