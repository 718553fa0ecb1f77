// RestDetector (rest_detector.hpp) against a plain implementation (two cascaded first-order
// smoothers, the exponential evaluated at every sample) on static-then-moving logs, and the rest
// verdict exactly at min_duration.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "attitude_sim.hpp"
#include "rest_detector.hpp"

namespace fusegraph::attitude_test {
namespace {

using attitude::RestDetector;
using attitude::RestDetectorParams;
// RestDetector

struct PlainRest {
  explicit PlainRest(const RestDetectorParams& p) : p(p) {}
  bool update(const Eigen::Vector3d& g, const Eigen::Vector3d* a, double dt) {
    if (!started) {
      g1 = g2 = g;
      if (a) a1 = a2 = *a;
      has_a = a != nullptr;
      started = true;
      return rest;
    }
    const double alpha = 1.0 - std::exp(-dt / p.filter_time);
    g1 = g1 + alpha * (g - g1);
    g2 = g2 + alpha * (g1 - g2);
    bool still = (g - g2).norm() < p.gyro_threshold;
    for (int i = 0; i < 3; ++i) still = still && std::abs(g2(i)) < p.gyro_max;
    if (a) {
      if (!has_a) {
        a1 = a2 = *a;
        has_a = true;
      }
      a1 = a1 + alpha * (*a - a1);
      a2 = a2 + alpha * (a1 - a2);
      still = still && (*a - a2).norm() < p.accel_threshold;
    }
    still_for = still ? still_for + dt : 0.0;
    rest = still_for >= p.min_duration;
    return rest;
  }
  RestDetectorParams p;
  Eigen::Vector3d g1 = Eigen::Vector3d::Zero(), g2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d a1 = Eigen::Vector3d::Zero(), a2 = Eigen::Vector3d::Zero();
  bool started = false, has_a = false, rest = false;
  double still_for = 0.0;
};

class AttitudeRestDetectorPlain : public ::testing::TestWithParam<double> {};  // jitter

TEST_P(AttitudeRestDetectorPlain, AgreesWithThePlainImplementation) {
  // 6 s still (gyro bias 0.5 °/s, noise), then the walk; missing accelerometer samples.
  const Motion motion(walk_config(20.0), 21, 6.0);
  ImuOptions o;
  o.duration = 20.0;
  o.jitter = GetParam();
  o.bias = Eigen::Vector3d(0.5, -0.3, 0.2) * kDeg;
  std::vector<ImuSample> v = simulate(motion, o);
  RestDetector d;
  PlainRest plain(RestDetectorParams{});
  int rest = 0, flips = 0;
  bool last = false;
  double worst = 0.0;
  for (std::size_t k = 0; k < v.size(); ++k) {
    const double dt = k == 0 ? 0.0 : v[k].t - v[k - 1].t;
    const Eigen::Vector3d* a = k % 50 == 7 ? nullptr : &v[k].accel;
    const bool r = d.update(v[k].gyro, a, dt);
    ASSERT_EQ(r, plain.update(v[k].gyro, a, dt)) << "t=" << v[k].t;
    ASSERT_EQ(r, d.at_rest());
    worst = std::max(worst, (d.gyro_lowpass() - plain.g2).norm());
    rest += r;
    flips += r != last;
    last = r;
  }
  std::printf("jitter %.1f: %d samples at rest, %d changes, worst |Δω_lp| %.2e rad/s\n", GetParam(),
              rest, flips, worst);
  EXPECT_GT(rest, 400);  // the static part (6 − 1.5 s at ≈ 100 Hz) and the walk's pauses, if any
  EXPECT_GE(flips, 1);
  EXPECT_LT(worst, 1e-12);  // expm1 vs 1 − exp and a cached α: rounding
}

INSTANTIATE_TEST_SUITE_P(Attitude, AttitudeRestDetectorPlain, ::testing::Values(0.0, 0.3));

TEST(AttitudeRestDetector, RestIsDeclaredExactlyAfterMinDuration) {
  // dt = 1/128 s (exact in binary, so the accumulated still time is exact): min_duration 1.5 s is
  // 192 intervals after the first sample.
  RestDetectorParams p;
  RestDetector d(p);
  const double dt = 1.0 / 128.0;
  std::mt19937_64 rng(9);
  std::normal_distribution<double> n(0.0, 1e-3);
  const Eigen::Vector3d bias(0.01, -0.005, 0.0), g(0.0, 0.0, 9.81);
  for (int k = 0; k <= 400; ++k) {
    const Eigen::Vector3d gyro = bias + Eigen::Vector3d(n(rng), n(rng), n(rng));
    const Eigen::Vector3d accel = g + 10.0 * Eigen::Vector3d(n(rng), n(rng), n(rng));
    const bool r = d.update(gyro, &accel, k == 0 ? 0.0 : dt);
    ASSERT_EQ(r, k >= 192) << "k=" << k << " (t = " << k * dt << " s)";
  }
  // A slow steady turn (3 °/s > gyro_max 2 °/s) is never rest; 1 °/s is, after 1.5 s.
  for (const double rate_deg : {3.0, 1.0}) {
    RestDetector turn(p);
    bool any = false;
    int first = -1;
    for (int k = 0; k <= 1000; ++k) {
      const Eigen::Vector3d gyro(0.0, 0.0, rate_deg * kDeg);
      if (turn.update(gyro, &g, k == 0 ? 0.0 : dt) && first < 0) first = k;
      any = any || turn.at_rest();
    }
    if (rate_deg > 2.0) {
      EXPECT_FALSE(any);
    } else {
      EXPECT_EQ(first, 192);
    }
  }
}

}  // namespace
}  // namespace fusegraph::attitude_test
