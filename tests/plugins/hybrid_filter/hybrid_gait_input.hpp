// The hybrid estimator's input of a simulated gait sample (hybrid_sim.hpp), for the hybrid-filter
// tests that feed the estimator by hand.
#pragma once

#include "hybrid_orientation_estimator.hpp"
#include "hybrid_sim.hpp"

namespace fusegraph::hybrid {

/// The stamp, gyro and accel of `d`, QRI as given; every other input at its default.
inline HybridInput gait_input(const test::GaitSample& d, bool qri = false) {
  HybridInput in;
  in.stamp = d.t;
  in.gyro = d.gyro;
  in.accel = d.accel;
  in.qri = qri;
  return in;
}

}  // namespace fusegraph::hybrid
