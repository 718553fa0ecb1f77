// The bad-input cases of attitude_bad_samples_test.cc and attitude_bad_stamps_test.cc on the
// simulated walk (3 s of rest, then walking, 100 Hz). Each case runs twice:
//   - into AttitudeFilter directly, every raw value passed on (the filter's own guards), with the
//     full 7×7 covariance checked at every sample: finite, symmetric, positive semi-definite;
//   - through attitude_filter in a graph (csv_source → node → csv_sink, or a replay source that
//     delivers the bad stamps to the node itself): one row per input row, every cell of every
//     row after the first estimate finite, the tilt covariance output PSD.
// In both, the effect of the event is measured as the inclination between the estimate and that
// of the same filter on the clean log, which must be back under 1° within 5 s (the bound).
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "attitude_filter.hpp"
#include "attitude_graph.hpp"
#include "attitude_sim.hpp"
#include "fusegraph/math/sample_clock.hpp"

namespace fusegraph::attitude_test {

using attitude::AttitudeFilter;
using attitude::AttitudeFilterParams;
using attitude::SampleUse;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

inline std::vector<ImuSample> walk(double duration, bool heel_strike, std::uint64_t seed = 5) {
  const Motion motion(walk_config(duration, heel_strike), seed, 3.0);
  ImuOptions o;
  o.duration = duration;
  o.bias = Eigen::Vector3d(0.004, -0.006, 0.003);
  o.seed = seed;
  return simulate(motion, o);
}

struct DirectRun {
  ErrorTrace error;                   // against the truth, at the real time of each sample
  std::vector<Eigen::Quaterniond> q;  // the estimate at each of those samples
  double worst_asymmetry = 0.0;       // max |P − Pᵀ| / max |P|
  double worst_eigenvalue = 0.0;      // min over samples of λ_min(P) / max |P|
  bool all_finite = true;
  int rejected = 0, propagated = 0, recoveries = 0;
};

// Every raw value goes to the filter (no NaN screening as the node does): dt from the stamps
// as the node takes it (the time of a rejected sample carried to the next one; a run of rows
// skipped for their stamps spanning more than max_gap makes the next dt a long gap).
inline DirectRun run_direct(const std::vector<ImuSample>& data,
                            const std::vector<double>& stamps = {},
                            const AttitudeFilterParams& p = {}) {
  AttitudeFilter f(p);
  SampleClock clock(p.max_gap);
  double pending = 0.0;
  int skipped_run = 0;
  DirectRun r;
  for (std::size_t k = 0; k < data.size(); ++k) {
    const ImuSample& s = data[k];
    const double t = stamps.empty() ? s.t : stamps[k];
    if (SampleClock::accepted(clock.tick(t))) {
      double dt = clock.dt() + pending;
      if (skipped_run * clock.median_dt() > p.max_gap) dt = std::max(dt, 2.0 * p.max_gap);
      skipped_run = 0;
      const SampleUse use =
          f.update(s.gyro, s.has_accel ? &s.accel : nullptr, dt, false, clock.median_dt());
      pending = use == SampleUse::kRejected && f.initialized() ? dt : 0.0;
      r.rejected += use == SampleUse::kRejected;
      r.propagated += use == SampleUse::kPropagated;
    } else {
      ++skipped_run;
    }
    if (!f.initialized()) continue;
    const auto& pm = f.covariance();
    r.all_finite = r.all_finite && f.orientation().coeffs().allFinite() && pm.allFinite() &&
                   f.gyro_bias().allFinite() && std::abs(f.orientation().norm() - 1.0) < 1e-12;
    const double scale = pm.cwiseAbs().maxCoeff();
    r.worst_asymmetry =
        std::max(r.worst_asymmetry, (pm - pm.transpose()).cwiseAbs().maxCoeff() / scale);
    const double lmin = Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 7, 7>>(
                            0.5 * (pm + pm.transpose()), Eigen::EigenvaluesOnly)
                            .eigenvalues()
                            .minCoeff();
    r.worst_eigenvalue = std::min(r.worst_eigenvalue, lmin / scale);
    r.error.t.push_back(s.t);  // the real time (the truth's), whatever the stamp said
    r.error.error.push_back(inclination_error(f.orientation_at_stamp(), s.truth));
    r.q.push_back(f.orientation_at_stamp());
  }
  r.recoveries = static_cast<int>(f.recoveries());
  return r;
}

inline void expect_healthy(const DirectRun& r) {
  ASSERT_FALSE(r.error.t.empty());
  EXPECT_TRUE(r.all_finite);
  // One copy of each block, the diagonal blocks symmetrised after every operation: the full
  // matrix is symmetric exactly (the earlier dense P was off by ~1e-16 after propagation-only
  // steps).
  EXPECT_EQ(r.worst_asymmetry, 0.0);
  EXPECT_GT(r.worst_eigenvalue, -1e-12);  // PSD to rounding
  EXPECT_EQ(r.recoveries, 0);             // bad input is rejected before it reaches the state
}

struct GraphRun {
  ErrorTrace error;
  std::vector<Eigen::Quaterniond> q;
  std::size_t rows = 0;
  bool all_finite = true;
  double worst_tilt_eigenvalue = 0.0;  // min λ of the 2×2 tilt covariance output / its max
  RunSummary summary;
};

// The node through a graph. `truth_rows[i]` is the sample behind output row i.
inline GraphRun run_graph(const test_support::TempDir& dir, const std::string& source_yaml,
                          const std::string& log, const std::vector<ImuSample>& truth_rows,
                          const std::string& params = "") {
  GraphRun g;
  const CsvTable out = run_pipeline(
      dir, pipeline_yaml(source_yaml, "attitude_filter", params, {"quaternion", "tilt_covariance"}),
      log, &g.summary);
  g.rows = out.rows.size();
  const int cq = out.column("quaternion"), cc = out.column("tilt_covariance");
  EXPECT_GE(cq, 0);
  EXPECT_GE(cc, 0);
  if (cq < 0 || cc < 0 || out.rows.size() != truth_rows.size()) return g;
  bool started = false;
  for (std::size_t i = 0; i < out.rows.size(); ++i) {
    const auto& row = out.rows[i];
    if (!started && std::isnan(row[cq])) continue;  // before the first estimate: empty cells
    started = true;
    for (int j = 0; j < static_cast<int>(row.size()); ++j) {
      // The tilt covariance is invalid (empty) until the first acquisition ends.
      if (j >= cc && j < cc + 4 && std::isnan(row[static_cast<std::size_t>(j)])) continue;
      g.all_finite = g.all_finite && std::isfinite(row[static_cast<std::size_t>(j)]);
    }
    if (std::isnan(row[cc])) {
      g.error.t.push_back(truth_rows[i].t);
      g.error.error.push_back(inclination_error(row_quaternion(row, cq), truth_rows[i].truth));
      g.q.push_back(row_quaternion(row, cq));
      continue;
    }
    Eigen::Matrix2d c;
    c << row[cc], row[cc + 1], row[cc + 2], row[cc + 3];
    // symmetric to rounding (a propagation-only step does not re-symmetrise P)
    g.all_finite = g.all_finite && std::abs(c(0, 1) - c(1, 0)) <= 1e-12 * c.cwiseAbs().maxCoeff();
    const Eigen::Vector2d l = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(c).eigenvalues();
    g.worst_tilt_eigenvalue =
        std::min(g.worst_tilt_eigenvalue, l.minCoeff() / l.cwiseAbs().maxCoeff());
    g.error.t.push_back(truth_rows[i].t);
    g.error.error.push_back(inclination_error(row_quaternion(row, cq), truth_rows[i].truth));
    g.q.push_back(row_quaternion(row, cq));
  }
  return g;
}

// What the bad input did: the inclination between the estimate and that of the same filter on
// the clean log, at the same sample (the walk's own error, which peaks at about 1.5° here with
// or without bad input, does not enter).
inline ErrorTrace deviation(const ErrorTrace& e, const std::vector<Eigen::Quaterniond>& q,
                            const DirectRun& clean) {
  ErrorTrace d;
  for (std::size_t i = 0; i < e.t.size(); ++i) {
    const auto it = std::lower_bound(clean.error.t.begin(), clean.error.t.end(), e.t[i]);
    if (it == clean.error.t.end() || *it != e.t[i]) continue;
    d.t.push_back(e.t[i]);
    d.error.push_back(
        inclination_error(q[i], clean.q[static_cast<std::size_t>(it - clean.error.t.begin())]));
  }
  return d;
}

// The time from the end of an event until the inclination error is under 1° for good (within
// the following `horizon` seconds), s.
inline double recovery_time(const ErrorTrace& e, double event_end, double horizon = 20.0) {
  double last = 0.0;
  for (std::size_t k = 0; k < e.t.size(); ++k) {
    if (e.t[k] >= event_end && e.t[k] < event_end + horizon && e.error[k] >= 1.0 * kDeg) {
      last = e.t[k] - event_end;
    }
  }
  return last;
}

// The bound of the issue: back under 1° within 5 s of the end of the event.
constexpr double kRecovery = 5.0;

// What an event did: how long until the estimate was back within 1° of the clean run's for
// good, and the largest error against the truth from kRecovery s after the event on (over 7 s).
struct Recovery {
  double time = 0.0;         // s
  double truth_after = 0.0;  // rad
};

// Prints the event's effect and returns it.
inline Recovery report(const char* name, const ErrorTrace& dev, const ErrorTrace& truth,
                       double event, double event_end) {
  Recovery r;
  r.time = recovery_time(dev, event_end);
  r.truth_after = truth.max(event_end + kRecovery, event_end + kRecovery + 7.0);
  std::printf(
      "%s: deviation from the clean run max %.3f°, under 1° %.2f s after the end; "
      "error vs truth max %.3f° before (10 s), %.3f° after (2 s), %.3f° from 5 s after\n",
      name, dev.max(event, event_end + 20.0) / kDeg, r.time, truth.max(event - 10.0, event) / kDeg,
      truth.max(event, event_end + 2.0) / kDeg, r.truth_after / kDeg);
  return r;
}

// Back under 1° within 5 s: of the clean run's estimate (the walk's own error, up to 0.6° here
// with or without the event, does not enter) and of the truth.
inline void expect_recovered(const Recovery& r, const char* what) {
  EXPECT_LT(r.time, kRecovery) << what;
  EXPECT_LT(r.truth_after, 1.0 * kDeg) << what;
}

class AttitudeRobustness : public ::testing::Test {
 protected:
  test_support::TempDir tmp_{"fusegraph_attitude_robust"};
};

}  // namespace fusegraph::attitude_test
