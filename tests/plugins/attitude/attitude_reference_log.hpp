// The log and the parameter cases of attitude_filter_reference_test.cc and
// attitude_smoother_reference_test.cc: a simulated walk that starts with a rest (the acquisition
// ends early at rest; rest detection, ZUPT and rest-bias updates run), with jittered stamps
// (correction intervals of 2 or 3 samples), a stretch of random drop-outs and one of consecutive
// drop-outs (the rate and force interpolation run), missing accelerometer samples (propagation
// only), a 0.5 s hole whose first sample after it has no accelerometer (the acquisition restarts
// without a force: re-acquired with the default max_gap_s 0.25, bridged with the 32-step cap
// where max_gap_s is 1), a long gap in the middle of the walk that ends at a moving sample (an
// acquisition in motion), and the truth's quasi-static label as the qri evidence.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <ostream>
#include <vector>

#include "attitude_filter.hpp"
#include "attitude_sim.hpp"

namespace fusegraph::attitude_test {

// 40 s at 100 Hz (≈ 3500 samples after the drops and the gaps): 4 s of rest, then the walk.
inline std::vector<ImuSample> reference_log(std::uint64_t seed) {
  const Motion motion(walk_config(40.0), seed, 4.0);
  ImuOptions o;
  o.duration = 40.0;
  o.jitter = 0.1;
  o.drop = 0.3;
  o.drop_from = 12.0;
  o.drop_to = 18.0;
  o.bias = Eigen::Vector3d(0.004, -0.006, 0.003);
  o.seed = seed;
  std::vector<ImuSample> v = simulate(motion, o);
  v = with_gap(v, 20.0, 20.12);  // ≈ 11 consecutive samples: a 12-step interpolation
  v = with_gap(v, 23.0, 23.5);   // ≈ 49: above max_gap 0.25 s; with max_gap 1 s the 32-step cap
  for (ImuSample& s : v) {
    if (s.t >= 23.5) {  // the first sample after the hole: no accelerometer
      s.has_accel = false;
      break;
    }
  }
  // A gap longer than max_gap that ends at a moving sample (dynamic phase, | ‖a‖ − g | > 1 m/s²).
  double gap_end = 28.4;
  for (const ImuSample& s : v) {
    if (s.t > gap_end && !s.quasi_static && std::abs(s.accel.norm() - 9.81) > 1.0) {
      gap_end = s.t;
      break;
    }
  }
  v = with_gap(v, 27.0, gap_end - 1e-9);
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (k % 97 == 50) v[k].has_accel = false;  // ≈ 1 % of the samples: propagation only
  }
  // The first and the last two samples without accelerometer: the filter starts at the second,
  // and the smoother's backward pass at the third from the end.
  v[0].has_accel = v[v.size() - 1].has_accel = v[v.size() - 2].has_accel = false;
  return v;
}

struct ReferenceCase {
  const char* name;
  attitude::AttitudeFilterParams params;
};

// gtest prints the case by its name, not its bytes.
inline void PrintTo(const ReferenceCase& c, std::ostream* os) { *os << c.name; }

inline std::vector<ReferenceCase> reference_cases() {
  std::vector<ReferenceCase> cases;
  cases.push_back({"defaults", {}});
  attitude::AttitudeFilterParams fixed;
  fixed.estimate_bias = false;
  fixed.initial_bias = Eigen::Vector3d(0.004, -0.006, 0.003);
  cases.push_back({"fixed_bias", fixed});
  attitude::AttitudeFilterParams fast;
  fast.tau_acc = 1.0;
  fast.rest_updates = false;
  fast.bias_max = 0.005;         // below the true |b_y|: the clip is active
  fast.tilt_sigma_max = 1.2e-4;  // about the steady-state tilt σ for τ = 1 s: the cap gates
  fast.acquire = 1.0;
  cases.push_back({"fast_no_rest_clipped_capped", fast});
  attitude::AttitudeFilterParams every;
  every.correction_interval = 0.0;  // one propagation and correction per sample
  every.accel_delay = 0.0;
  cases.push_back({"every_sample_no_delay", every});
  attitude::AttitudeFilterParams bridged;
  bridged.correction_interval = 0.1;  // ≈ 10 samples per interval
  bridged.max_gap = 1.0;              // the 0.5 s hole bridged, with the 32-step cap
  bridged.accel_delay = -0.004;
  bridged.quasi_static_min = 0.2;
  cases.push_back({"long_interval_bridged", bridged});
  return cases;
}

}  // namespace fusegraph::attitude_test
