// The simulator's motion is physically consistent (ALGORITHM §8.1): the body rate integrates to
// the orientation, it equals E⁻¹(θ)·θ̇ (a second, independent formula), and at quasi-static
// samples the specific force is gravity plus at most the configured micro-acceleration.
#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "fusegraph/math/rotation.hpp"
#include "fusegraph/sim/calibration_session.hpp"
#include "fusegraph/sim/walking.hpp"
#include "sim_test_util.hpp"

namespace fusegraph::sim {
namespace {

using testing::angle_between;

/// RK4 on q̇ = ½ q ⊗ [0, ω(t)] with the trajectory's analytic body rate.
Eigen::Quaterniond integrate_rk4(const Trajectory& traj, double t0, double t1, double h) {
  auto f = [&](double t, const Eigen::Quaterniond& q) {
    const Eigen::Vector3d w = traj.body_rate(t);
    Eigen::Quaterniond d = q * Eigen::Quaterniond(0.0, w.x(), w.y(), w.z());
    d.coeffs() *= 0.5;
    return d;
  };
  auto axpy = [](const Eigen::Quaterniond& q, double a, const Eigen::Quaterniond& k) {
    return Eigen::Quaterniond(q.coeffs() + a * k.coeffs());
  };
  Eigen::Quaterniond q = traj.orientation(t0);
  const int n = static_cast<int>(std::lround((t1 - t0) / h));
  for (int i = 0; i < n; ++i) {
    const double t = t0 + i * h;
    const Eigen::Quaterniond k1 = f(t, q);
    const Eigen::Quaterniond k2 = f(t + h / 2, axpy(q, h / 2, k1));
    const Eigen::Quaterniond k3 = f(t + h / 2, axpy(q, h / 2, k2));
    const Eigen::Quaterniond k4 = f(t + h, axpy(q, h, k3));
    q.coeffs() += h / 6 * (k1.coeffs() + 2 * k2.coeffs() + 2 * k3.coeffs() + k4.coeffs());
    q.normalize();
  }
  return q;
}

TEST(SimPhysics, WalkingBodyRateIntegratesToTheOrientation) {
  WalkingMotionConfig c;
  c.duration = 30.0;
  c.sway_roll = 5.0 * std::numbers::pi / 180;
  c.yaw_amplitude = 60.0 * std::numbers::pi / 180;
  c.yaw_period = 10.0;
  const WalkingTrajectory traj(c, 7);
  const Eigen::Quaterniond q_end = integrate_rk4(traj, 0.0, 30.0, 1e-3);
  EXPECT_LT(angle_between(q_end, traj.orientation(30.0)), 1e-9);
  // Not trivial: the orientation really moved.
  EXPECT_GT(angle_between(traj.orientation(0.0), traj.orientation(2.5)), 0.05);
}

TEST(SimPhysics, WalkingBodyRateEqualsInverseEulerRateMatrixTimesEulerRates) {
  WalkingMotionConfig c;
  c.sway_roll = 20.0 * std::numbers::pi / 180;  // large angles: the E⁻¹ coupling terms matter
  c.sway_pitch = 25.0 * std::numbers::pi / 180;
  const WalkingTrajectory traj(c, 3);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> time(0.0, c.duration);
  double largest = 0.0;
  for (int i = 0; i < 200; ++i) {
    const double t = time(rng);
    const Eigen::Vector3d expected =
        rotation::euler_rate_matrix_inverse<double>(traj.euler(t)) * traj.euler_rate(t);
    EXPECT_LT((traj.body_rate(t) - expected).norm(), 1e-12) << "t = " << t;
    largest = std::max(largest, expected.norm());
  }
  EXPECT_GT(largest, 0.3);  // rad/s: the sway is fast enough to make the check meaningful
}

TEST(SimPhysics, CalibrationSessionRateIntegratesAndIsZeroWhenStatic) {
  CalibrationSessionConfig c;
  c.initial_static = 2.0;
  c.poses_per_temperature = 8;
  const CalibrationTrajectory traj(c, 11);
  const double end = traj.duration();
  EXPECT_LT(angle_between(integrate_rk4(traj, 0.0, end, 1e-3), traj.orientation(end)), 1e-9);
  int static_segments = 0;
  for (const SessionSegment& s : traj.segments()) {
    const double mid = 0.5 * (s.start + s.end);
    if (s.kind == SessionSegment::Kind::kStatic) {
      ++static_segments;
      EXPECT_TRUE(traj.quasi_static(mid));
      EXPECT_EQ(traj.body_rate(mid).norm(), 0.0);
      EXPECT_EQ(traj.world_acceleration(mid).norm(), 0.0);
      EXPECT_LT(angle_between(traj.orientation(s.start), traj.orientation(s.end - 1e-9)), 1e-12);
    } else {
      EXPECT_FALSE(traj.quasi_static(mid));
      EXPECT_GT(traj.body_rate(mid).norm(), 0.1);
    }
  }
  // initial static + (3 temperatures × 8 holds) + 2 soaks
  EXPECT_EQ(static_segments, 1 + 3 * 8 + 2);
}

TEST(SimPhysics, CalibrationPosesShowEveryFaceUpAtEveryTemperature) {
  CalibrationSessionConfig c;
  const CalibrationTrajectory traj(c, 2);
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  for (double temperature : c.temperatures) {
    for (int axis = 0; axis < 3; ++axis) {
      for (double sign : {1.0, -1.0}) {
        bool found = false;
        for (const SessionSegment& s : traj.segments()) {
          if (s.kind != SessionSegment::Kind::kStatic || s.temperature_from != temperature ||
              s.temperature_to != temperature) {
            continue;
          }
          const Eigen::Vector3d g_body = s.from.conjugate() * up;  // Rᵀ·e_z
          if (sign * g_body(axis) > 1.0 - 1e-12) found = true;
        }
        EXPECT_TRUE(found) << "axis " << axis << " sign " << sign << " at " << temperature;
      }
    }
  }
}

TEST(SimPhysics, QuasiStaticSamplesReadGravityWithinTheMicroAcceleration) {
  Scenario s = testing::noiseless_walk(60.0);
  s.channels = ChannelModel::triad();
  const std::unique_ptr<Trajectory> traj = make_trajectory(s);
  ImuSynthesizer imu(*traj, s.errors, s.channels, s.seed);
  ImuSample x;
  double worst_qs = 0.0, worst_dynamic = 0.0;
  int qs = 0;
  while (imu.next(x)) {
    const Eigen::Vector3d gravity =
        x.orientation.conjugate() * Eigen::Vector3d(0.0, 0.0, s.errors.gravity);
    const Eigen::Vector3d f(x.accel_raw(0), x.accel_raw(1), x.accel_raw(2));
    EXPECT_LT((f - x.specific_force).norm(), 1e-15);  // triad in SI, noise off: f is the truth
    if (x.quasi_static) {
      worst_qs = std::max(worst_qs, (f - gravity).norm());
      ++qs;
    } else {
      worst_dynamic = std::max(worst_dynamic, (f - gravity).norm());
    }
  }
  EXPECT_GT(qs, 1000);
  EXPECT_LE(worst_qs, std::sqrt(3.0) * s.walking.micro_accel + 1e-12);
  EXPECT_GT(worst_qs, 0.5 * s.walking.micro_accel);     // the micro-acceleration is present
  EXPECT_GT(worst_dynamic, s.walking.heel_strike_min);  // heel strikes only while dynamic
}

TEST(SimPhysics, QuasiStaticFractionMatchesTheConfiguredOne) {
  for (double lambda : {0.2, 0.5, 0.8}) {
    Scenario s = testing::noiseless_walk(600.0);
    s.walking.quasi_static_fraction = lambda;
    s.walking.period_jitter = 0.2;
    s.errors.sample_rate = 100.0;
    const std::unique_ptr<Trajectory> traj = make_trajectory(s);
    ImuSynthesizer imu(*traj, s.errors, s.channels, 4);
    ImuSample x;
    std::int64_t qs = 0, n = 0;
    while (imu.next(x)) {
      qs += x.quasi_static;
      ++n;
    }
    // ~500 cycles with random periods: the measured fraction is within ~1/cycles of λ.
    EXPECT_NEAR(static_cast<double>(qs) / n, lambda, 0.01) << "lambda " << lambda;
  }
}

}  // namespace
}  // namespace fusegraph::sim
