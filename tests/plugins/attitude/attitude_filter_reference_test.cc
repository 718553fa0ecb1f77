// AttitudeFilter against ReferenceFilter (attitude_reference.hpp, a second implementation written
// the long way), fed the same inputs: the log of attitude_reference_log.hpp, under five parameter
// sets. The plugin's hot path (ErrorCovariance's block-wise F P Fᵀ of the accumulated transition
// and its closed-form process noise, P − K S Kᵀ with a symmetrised result, the closed-form steady
// state, the series quaternion exponential, FromTwoVectors of a running correction) must agree
// with it to rounding over a few thousand samples.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "attitude_filter.hpp"
#include "attitude_reference.hpp"
#include "attitude_reference_log.hpp"
#include "attitude_sim.hpp"
#include "fusegraph/math/sample_clock.hpp"

namespace fusegraph::attitude_test {
namespace {

using attitude::AttitudeFilter;
using attitude::AttitudeFilterParams;
using attitude::SampleUse;

class AttitudeFilterReference : public ::testing::TestWithParam<ReferenceCase> {};

TEST_P(AttitudeFilterReference, AgreesWithTheLongWayToRounding) {
  const AttitudeFilterParams p = GetParam().params;
  std::vector<ImuSample> data = reference_log(11);
  // Bad samples the filter screens itself (the node screens NaN before): a gyro beyond gyro_max
  // and a non-finite one (rejected), an accelerometer beyond accel_max and a non-finite one
  // (propagated only).
  data[1500].gyro.y() = 1e154;
  data[1700].gyro.x() = std::nan("");
  data[1900].accel.z() = -200.0;
  data[2100].accel.x() = std::nan("");
  AttitudeFilter filter(p);
  ReferenceFilter reference(p);
  SampleClock clock(p.max_gap);
  double worst_q = 0.0, worst_b = 0.0, worst_p = 0.0, worst_nis = 0.0, worst_v = 0.0;
  int updated = 0, propagated = 0, reacquired = 0, rejected = 0, rest = 0, interpolated = 0,
      corrected = 0, loop = 0;
  for (std::size_t k = 0; k < data.size(); ++k) {
    const ImuSample& s = data[k];
    ASSERT_TRUE(SampleClock::accepted(clock.tick(s.t)));
    const double dt = clock.dt(), nominal = clock.median_dt();
    const bool evidence = s.quasi_static;
    const Eigen::Vector3d* a = s.has_accel ? &s.accel : nullptr;
    const SampleUse use = filter.update(s.gyro, a, dt, evidence, nominal);
    const SampleUse ref_use = reference.update(s.gyro, a, dt, evidence, nominal);
    ASSERT_EQ(static_cast<int>(use), static_cast<int>(ref_use)) << "k=" << k << " t=" << s.t;
    ASSERT_EQ(filter.initialized(), reference.initialized());
    ASSERT_EQ(filter.at_rest(), reference.at_rest()) << "t=" << s.t;
    ASSERT_EQ(filter.corrected(), reference.corrected()) << "t=" << s.t;
    updated += use == SampleUse::kUpdated;
    propagated += use == SampleUse::kPropagated;
    reacquired += use == SampleUse::kReacquired;
    rejected += use == SampleUse::kRejected;
    rest += filter.at_rest();
    corrected += filter.corrected();
    loop += reference.loop_ran();
    interpolated += nominal > 0.0 && dt > 1.5 * nominal && dt <= p.max_gap;
    if (!filter.initialized()) continue;
    worst_q = std::max(worst_q, angle_between(filter.orientation(), reference.orientation()));
    worst_b = std::max(worst_b, (filter.gyro_bias() - reference.gyro_bias()).cwiseAbs().maxCoeff());
    // Each covariance entry relative to its own scale √(P_ii P_jj).
    const Mat7 pf = filter.covariance();
    const Mat7& pr = reference.covariance();
    for (int i = 0; i < 7; ++i) {
      for (int j = 0; j < 7; ++j) {
        const double scale = std::sqrt(pr(i, i) * pr(j, j));
        if (scale == 0.0) {
          ASSERT_EQ(pf(i, j), 0.0) << i << "," << j << " t=" << s.t;
        } else {
          worst_p = std::max(worst_p, std::abs(pf(i, j) - pr(i, j)) / scale);
        }
      }
    }
    // The last correction's innovation (v̂ before it), S and NIS, held between corrections.
    const double sv = std::sqrt(reference.innovation_covariance().trace());
    if (sv > 0.0) {
      worst_v = std::max(worst_v, (filter.innovation() - reference.innovation()).norm() / sv);
      worst_v =
          std::max(worst_v, (filter.innovation_covariance() - reference.innovation_covariance())
                                    .cwiseAbs()
                                    .maxCoeff() /
                                (sv * sv));
    }
    worst_nis = std::max(worst_nis,
                         std::abs(filter.nis() - reference.nis()) / std::max(1.0, reference.nis()));
  }
  std::printf(
      "[%s] %zu samples: %d updated, %d propagated, %d reacquired, %d rejected, %d at rest, "
      "%d interpolated, "
      "%d corrected (%d of several samples), tilt noise capped %d; acquisitions at rest %d, in "
      "motion %d, from quasi-static samples %d, restarted without a force %d; worst |Δq| %.2e "
      "rad, |Δb| %.2e rad/s, ΔP/scale %.2e, Δ(v̂, S)/scale %.2e, ΔNIS %.2e\n",
      GetParam().name, data.size(), updated, propagated, reacquired, rejected, rest, interpolated,
      corrected, reference.multi_sample_corrections, reference.capped_tilt_noise,
      reference.acquisitions_at_rest, reference.acquisitions_in_motion,
      reference.acquisitions_still_mean, reference.restarts_without_accel, worst_q, worst_b,
      worst_p, worst_v, worst_nis);
  // Every path of update() ran.
  EXPECT_GT(updated, 3000);
  EXPECT_GT(propagated, 20);
  EXPECT_GT(interpolated, 100);
  EXPECT_EQ(corrected, reference.velocity_corrections);
  EXPECT_GT(corrected, 0.9 * reference.corrections);  // all but those of intervals without a
                                                      // usable accelerometer sample
  if (p.correction_interval == 0.0) {
    EXPECT_EQ(reference.multi_sample_corrections, 0);
    EXPECT_EQ(reference.corrections, loop);  // every sample of the loop
  } else {
    // Intervals of several samples, but for those a drop-out or a gap makes long on its own.
    EXPECT_GT(reference.multi_sample_corrections, 0.9 * reference.corrections);
    EXPECT_GT(reference.corrections, 0.8 * 35.0 / std::max(p.correction_interval, 0.03));
  }
  EXPECT_GE(reference.acquisitions_in_motion, 1);  // after the 27 s gap (and the 23.5 s one)
  if (p.rest_updates) {
    EXPECT_GT(rest, 150);
  }
  // The start at rest ends the acquisition early (the detector runs without rest_updates too)
  // when rest comes before acquire_s does.
  if (p.acquire > p.rest.min_duration) {
    EXPECT_GE(reference.acquisitions_at_rest, 1);
  } else {
    EXPECT_EQ(reference.acquisitions_at_rest, 0);
  }
  // The first sample (no accelerometer), the two gyro spikes, and the first sample after the
  // 0.5 s hole where that is a gap (no accelerometer either).
  EXPECT_EQ(rejected, 3 + reference.restarts_without_accel);
  EXPECT_GE(reference.acquisitions_still_mean, 1);
  if (p.max_gap < 0.5) {
    EXPECT_EQ(reacquired, 2);  // the start and the 27 s gap; the 23.5 s one restarts without
    EXPECT_EQ(reference.restarts_without_accel, 1);  // a force, and begins at its next sample
  } else {
    EXPECT_EQ(reacquired, 2);
    EXPECT_EQ(reference.restarts_without_accel, 0);
  }
  if (std::string(GetParam().name).find("capped") != std::string::npos) {
    EXPECT_GT(reference.capped_tilt_noise, 0);
    EXPECT_LT(reference.capped_tilt_noise, reference.corrections);
  }
  // The two differ only in the order of rounding, amplified over ~3500 samples: ≤ 6e-12
  // measured, 1e-9 asserted.
  EXPECT_LT(worst_q, 1e-9);
  EXPECT_LT(worst_b, 1e-9);
  EXPECT_LT(worst_p, 1e-9);
  EXPECT_LT(worst_v, 1e-9);
  EXPECT_LT(worst_nis, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Attitude, AttitudeFilterReference, ::testing::ValuesIn(reference_cases()),
                         [](const auto& info) { return std::string(info.param.name); });

// corrected(): "whether the last update() applied the pseudo-measurement v̂ = 0 (it ended a
// correction interval that held an accelerometer sample); false on every other sample"
// (attitude_filter.hpp). With a correction every sample, that is a sample of the filter loop with
// a usable accelerometer sample: not a rejected sample, not a step of an acquisition (which also
// returns kUpdated), not a sample without accelerometer. (It kept a stale true through the
// acquisitions and rejected samples until befa03c: 606 of these 3604 samples.)
TEST(AttitudeFilterContract, CorrectedIsTrueExactlyWhenVZeroWasApplied) {
  AttitudeFilterParams p;
  p.correction_interval = 0.0;
  const std::vector<ImuSample> data = reference_log(11);
  AttitudeFilter filter(p);
  ReferenceFilter reference(p);  // only for which samples ran the loop
  SampleClock clock(p.max_gap);
  int wrong = 0, outside_loop = 0, updated_outside = 0, corrected = 0;
  for (const ImuSample& s : data) {
    ASSERT_TRUE(SampleClock::accepted(clock.tick(s.t)));
    const Eigen::Vector3d* a = s.has_accel ? &s.accel : nullptr;
    const SampleUse use = filter.update(s.gyro, a, clock.dt(), s.quasi_static, clock.median_dt());
    reference.update(s.gyro, a, clock.dt(), s.quasi_static, clock.median_dt());
    const bool expected = reference.loop_ran() && use == SampleUse::kUpdated;
    wrong += filter.corrected() != expected;
    outside_loop += !reference.loop_ran();
    updated_outside += !reference.loop_ran() && use == SampleUse::kUpdated;
    corrected += filter.corrected();
  }
  std::printf(
      "corrected() on %d of %zu samples, against the contract on %d; %d samples outside "
      "the loop, %d of them kUpdated (acquisition)\n",
      corrected, data.size(), wrong, outside_loop, updated_outside);
  EXPECT_GT(outside_loop, 300);     // the acquisitions (≈ 1.5 + 3 + 3 s) and the rejected samples
  EXPECT_GT(updated_outside, 300);  // the acquisitions' samples
  EXPECT_GT(corrected, 2500);
  EXPECT_EQ(wrong, 0);
}

}  // namespace
}  // namespace fusegraph::attitude_test
