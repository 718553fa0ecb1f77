// Properties of the attitude estimator on simulated walks against their truth (attitude_sim.hpp):
//  - the inclination error does not depend on the sample rate (100 vs 400 Hz at one noise
//    density), nor much on jitter and drop-outs;
//  - a long gap is re-acquired;
//  - the smoother beats the filter.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include "attitude_filter.hpp"
#include "attitude_sim.hpp"
#include "attitude_smoother.hpp"

namespace fusegraph::attitude_test {
namespace {

using attitude::AttitudeSmoother;

// The walk of the rate, jitter and drop-out comparisons: 3 s of rest, then 57 s of walking, a
// constant bias, noise at the plugin's densities.
ImuOptions walk_options(double rate, std::uint64_t seed) {
  ImuOptions o;
  o.rate = rate;
  o.duration = 60.0;
  o.bias = Eigen::Vector3d(0.004, -0.006, 0.003);
  o.seed = seed;
  return o;
}

TEST(AttitudeRate, InclinationErrorIsTheSameAt100And400Hz) {
  for (const std::uint64_t seed : {1u, 2u}) {
    const Motion motion(walk_config(60.0), seed, 3.0);
    const double e100 = run_filter(simulate(motion, walk_options(100.0, seed))).rms(10.0);
    const double e400 = run_filter(simulate(motion, walk_options(400.0, seed + 100))).rms(10.0);
    std::printf("seed %llu: inclination RMSE %.4f° at 100 Hz, %.4f° at 400 Hz (ratio %.3f)\n",
                static_cast<unsigned long long>(seed), e100 / kDeg, e400 / kDeg, e400 / e100);
    EXPECT_NEAR(e400 / e100, 1.0, 0.10);  // the bound; measured 0.987 and 0.997
    EXPECT_LT(e100, 1.0 * kDeg);
  }
}

TEST(AttitudeRate, JitterAndDropOutsCostLittle) {
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    const Motion motion(walk_config(60.0), seed, 3.0);
    ImuOptions o = walk_options(100.0, seed);
    const double regular = run_filter(simulate(motion, o)).rms(10.0);
    o.jitter = 0.2;
    const double jittered = run_filter(simulate(motion, o)).rms(10.0);
    o.drop = 0.3;  // and the jitter
    const double dropped = run_filter(simulate(motion, o)).rms(10.0);
    std::printf(
        "seed %llu: inclination RMSE regular %.4f°, ±20 %% jitter %.4f° (×%.3f), "
        "jitter and 30 %% dropped %.4f° (×%.3f)\n",
        static_cast<unsigned long long>(seed), regular / kDeg, jittered / kDeg, jittered / regular,
        dropped / kDeg, dropped / regular);
    // Measured (seeds 1-3): jitter ×1.001-1.005, jitter and drops ×1.025-1.082. The error is the
    // low-passed dynamic acceleration, which the sampling does not change; the drops add the
    // interpolation's error and take 30 % of the accelerometer samples. Asserted: ×1.05 and
    // ×1.15.
    EXPECT_LT(jittered / regular, 1.05);
    EXPECT_LT(dropped / regular, 1.15);
  }
}

TEST(AttitudeGap, ALongGapIsReacquiredWithinFiveSeconds) {
  const Motion motion(walk_config(50.0), 4, 3.0);
  ImuOptions o = walk_options(100.0, 4);
  o.duration = 50.0;
  const double gap_from = 25.0, gap_to = 28.0;  // 3 s without samples, mid-walk
  const std::vector<ImuSample> data = with_gap(simulate(motion, o), gap_from, gap_to);
  NodeLikeDriver d;
  ErrorTrace e;
  std::int64_t before = -1;
  for (const ImuSample& s : data) {
    if (s.t > gap_from && before < 0) before = d.filter.reacquisitions();
    d.feed(s);
    e.t.push_back(s.t);
    e.error.push_back(inclination_error(d.filter.orientation(), s.truth));
  }
  const double just_after = e.max(gap_to, gap_to + 0.05), after = e.max(gap_to + 5.0, 50.0);
  std::printf(
      "re-acquisitions at the gap %lld; inclination error before %.3f°, right after "
      "%.3f°, max from 5 s after %.3f°\n",
      static_cast<long long>(d.filter.reacquisitions() - before), e.max(10.0, gap_from) / kDeg,
      just_after / kDeg, after / kDeg);
  EXPECT_GE(d.filter.reacquisitions() - before, 1);
  EXPECT_LT(after, 1.0 * kDeg);
}

TEST(AttitudeSmootherAccuracy, IsMoreAccurateThanTheFilter) {
  for (const std::uint64_t seed : {1u, 3u}) {
    const Motion motion(walk_config(60.0), seed, 3.0);
    const std::vector<ImuSample> data = simulate(motion, walk_options(100.0, seed));
    const ErrorTrace filter = run_filter(data);
    AttitudeSmoother smoother;
    for (const ImuSample& d : data) {
      AttitudeSmoother::Sample s;
      s.t = d.t;
      s.gyro = d.gyro;
      s.accel = d.accel;
      s.has_accel = true;
      smoother.add(s);
    }
    smoother.smooth();
    ErrorTrace smoothed;
    for (std::size_t k = 0; k < data.size(); ++k) {
      ASSERT_TRUE(smoother.estimate(k).valid);
      smoothed.t.push_back(data[k].t);
      smoothed.error.push_back(inclination_error(smoother.estimate(k).orientation, data[k].truth));
    }
    const double ef = filter.rms(10.0), es = smoothed.rms(10.0), es_all = smoothed.rms(0.0);
    std::printf(
        "seed %llu: inclination RMSE from 10 s: filter %.4f°, smoother %.4f° (×%.2f); "
        "smoother over the whole log %.4f°\n",
        static_cast<unsigned long long>(seed), ef / kDeg, es / kDeg, es / ef, es_all / kDeg);
    // Measured ×0.86 and ×0.66.
    EXPECT_LT(es, ef);
    EXPECT_LT(es_all, ef);  // even with the start, which the filter is not charged for
  }
}

}  // namespace
}  // namespace fusegraph::attitude_test
