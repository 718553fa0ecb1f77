// The parameters and ports that `attitude_filter` and `attitude_smoother` share: one reader and
// one declaration, so that both nodes list, check and default them identically (defaults come
// from AttitudeFilterParams).
#pragma once

#include "attitude_filter.hpp"
#include "fusegraph/node.hpp"
#include "fusegraph/params.hpp"

namespace fusegraph::attitude {

AttitudeFilterParams read_attitude_params(const Params& p);

/// The inputs of both nodes and their orientation outputs.
struct AttitudePorts {
  InputPort<3> gyro, accel;
  InputPort<1> qri;
  OutputPort<4> quaternion;
  OutputPort<3> euler;
  /// Declares gyro, accel, qri (optional), quaternion and euler.
  void declare(Ports& ports);
};

}  // namespace fusegraph::attitude
