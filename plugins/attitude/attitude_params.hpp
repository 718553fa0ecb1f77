// The parameters that `attitude_filter` and `attitude_smoother` share: one reader, so that both
// nodes list, check and default them identically (defaults come from AttitudeFilterParams).
#pragma once

#include "attitude_filter.hpp"
#include "fusegraph/params.hpp"

namespace fusegraph::attitude {

AttitudeFilterParams read_attitude_params(const Params& p);

}  // namespace fusegraph::attitude
