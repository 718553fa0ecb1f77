// RestDetector (fusegraph/math/rest_detector.hpp, shared by the attitude estimator and the
// gravity monitor) against a plain implementation (two cascaded first-order smoothers, the
// exponential evaluated at every sample, the norms written out) on still-then-moving logs with
// regular and jittered stamps and missing accelerometer samples; and the rest verdict exactly at
// min_duration, a slow turn never rest.
#include "fusegraph/math/rest_detector.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

namespace fusegraph {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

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

struct Sample {
  double t = 0.0;
  Eigen::Vector3d gyro, accel;
};

// 20 s at 100 Hz (each dt uniform in T·[1 − jitter, 1 + jitter]): still for 6 s and again in
// [12, 16) s (gyro bias 0.5 °/s, noise), moving in between and after (rates up to 0.5 rad/s,
// accelerations up to 1.5 m/s², both well beyond the thresholds).
std::vector<Sample> still_and_moving(double jitter, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(1.0 - jitter, 1.0 + jitter);
  const Eigen::Vector3d bias = Eigen::Vector3d(0.5, -0.3, 0.2) * kDegree;
  const double w = 2.0 * std::numbers::pi;
  std::vector<Sample> v;
  for (double t = 0.0; t <= 20.0; t += 0.01 * u(rng)) {
    const bool still = t < 6.0 || (t >= 12.0 && t < 16.0);
    Sample s;
    s.t = t;
    s.gyro = bias + 1.75e-3 * Eigen::Vector3d(n(rng), n(rng), n(rng));
    s.accel = Eigen::Vector3d(0.0, 0.0, 9.81) + 0.05 * Eigen::Vector3d(n(rng), n(rng), n(rng));
    if (!still) {
      s.gyro += Eigen::Vector3d(0.5 * std::sin(w * 0.8 * t), 0.3 * std::cos(w * 1.1 * t),
                                0.2 * std::sin(w * 0.5 * t));
      s.accel += Eigen::Vector3d(1.5 * std::sin(w * 1.6 * t), 1.0 * std::cos(w * 0.9 * t),
                                 0.8 * std::sin(w * 2.1 * t));
    }
    v.push_back(s);
  }
  return v;
}

class RestDetectorPlain : public ::testing::TestWithParam<double> {};  // jitter

TEST_P(RestDetectorPlain, AgreesWithThePlainImplementation) {
  const std::vector<Sample> v = still_and_moving(GetParam(), 21);
  RestDetector d;
  PlainRest plain(RestDetectorParams{});
  int rest = 0, flips = 0;
  bool last = false;
  double worst_gyro = 0.0, worst_accel = 0.0;
  for (std::size_t k = 0; k < v.size(); ++k) {
    const double dt = k == 0 ? 0.0 : v[k].t - v[k - 1].t;
    const Eigen::Vector3d* a = k % 50 == 7 ? nullptr : &v[k].accel;  // 2 % missing
    const bool r = d.update(v[k].gyro, a, dt);
    ASSERT_EQ(r, plain.update(v[k].gyro, a, dt)) << "t=" << v[k].t;
    ASSERT_EQ(r, d.at_rest());
    worst_gyro = std::max(worst_gyro, (d.gyro_lowpass() - plain.g2).norm());
    worst_accel = std::max(worst_accel, (d.accel_lowpass() - plain.a2).norm());
    rest += r;
    flips += r != last;
    last = r;
  }
  std::printf(
      "jitter %.1f: %d samples at rest, %d changes, worst |Δω_lp| %.2e rad/s, |Δa_lp| "
      "%.2e m/s²\n",
      GetParam(), rest, flips, worst_gyro, worst_accel);
  // The first still phase less rest_min_s, 4.5 s at ≈ 100 Hz, and some of the second: at most
  // 4 − 1.5 s of it, less the ≈ 1 s the low-passed gyro takes to settle below 2 °/s after motion.
  EXPECT_GT(rest, 480);
  EXPECT_LT(rest, 700);
  EXPECT_EQ(flips, 4);           // on and off, twice
  EXPECT_LT(worst_gyro, 1e-12);  // expm1 vs 1 − exp, a cached α: rounding
  EXPECT_LT(worst_accel, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Math, RestDetectorPlain, ::testing::Values(0.0, 0.3));

TEST(RestDetector, RestIsDeclaredExactlyAfterMinDuration) {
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
      const Eigen::Vector3d gyro(0.0, 0.0, rate_deg * kDegree);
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
}  // namespace fusegraph
