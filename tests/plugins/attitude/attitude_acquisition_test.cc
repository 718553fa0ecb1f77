// AttitudeFilter's acquisition (attitude_filter.hpp, README "Acquisition without assuming rest")
// against closed forms. The body turns at a constant rate ω (1 rad/s: never quasi-static by the
// filter's own test, never at rest) from a tilted pose q0, so q(t) = q0 ⊗ exp(ω t), every gyro
// sample is ω exactly and the filter's gyro frame is q0⁻¹ q(t) (the first sample starts it at the
// identity). The specific force of sample k is q(t_k)⁻¹ (a_w(t_k) + g ẑ), so its mean in the gyro
// frame over the samples so far is q0⁻¹ (S_k + g t_k ẑ) / t_k with S_k = Σ_{i ≤ k} a_w(t_i)·dt, and
// the estimated "up" in the sensor frame is q(t_k)⁻¹ (S_k + g t_k ẑ)/‖·‖: the inclination error
// is atan(‖S_k‖ / (g t_k)) exactly, at every sample. (The first sample weighs 1e-9 s, "until
// others arrive": S_k and t_k include it.) dt = 1/128 s keeps every sum of dt exact.
// The accelerometer here has no lag: accel_delay_s is 0 (the acquisition compensates it as the
// loop does; attitude_rotation_bias_test.cc tests that). Also the two ways the acquisition ends: at
// rest (early, at rest_min_s) and after acquire_s in motion, each at the loop's steady state (the
// Riccati fixed point, attitude_reference.hpp), with the body's velocity unknown
// (velocity_sigma_acquired) only in motion.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>

#include "attitude_filter.hpp"
#include "attitude_reference.hpp"
#include "attitude_sim.hpp"

namespace fusegraph::attitude_test {
namespace {

using attitude::AttitudeFilter;
using attitude::AttitudeFilterParams;
using attitude::SampleUse;

constexpr double kDt = 1.0 / 128.0;
constexpr double kFirstWeight = 1e-9;  // s: the weight of the acquisition's first sample

// max |a_ij − b_ij| / √(b_ii b_jj) over the entries with a nonzero scale.
double scaled_difference(const Mat7& a, const Mat7& b) {
  double worst = 0.0;
  for (int i = 0; i < 7; ++i) {
    for (int j = 0; j < 7; ++j) {
      const double scale = std::sqrt(b(i, i) * b(j, j));
      worst = std::max(
          worst, scale > 0.0 ? std::abs(a(i, j) - b(i, j)) / scale : std::abs(a(i, j) - b(i, j)));
    }
  }
  return worst;
}

// The steady-state start of eq. (3)'s loop with the bias prior (the first acquisition) and, in
// motion, the velocity unknown to velocity_sigma_acquired.
Mat7 expected_start(const AttitudeFilterParams& p, bool at_rest) {
  const double q = p.gyro_noise * p.gyro_noise;
  const double r_c = p.gravity * p.gravity * q * std::pow(p.tau_acc, 4) / 4.0;
  Mat7 e = Mat7::Zero();
  e.topLeftCorner<4, 4>() = steady_state_covariance(p.gravity, q, r_c);
  if (!at_rest) {
    e(0, 0) += p.velocity_sigma_acquired * p.velocity_sigma_acquired;
    e(1, 1) += p.velocity_sigma_acquired * p.velocity_sigma_acquired;
  }
  e.bottomRightCorner<3, 3>() = p.bias_sigma_init * p.bias_sigma_init * Eigen::Matrix3d::Identity();
  return e;
}

// The defaults with an accelerometer that does not lag the gyro.
AttitudeFilterParams undelayed() {
  AttitudeFilterParams p;
  p.accel_delay = 0.0;
  return p;
}

struct AcquisitionRun {
  double worst = 0.0;        // max over the acquisition of |error − atan(‖S_k‖/(g t_k))|, rad
  double largest = 0.0;      // the largest closed-form error it had to follow, rad
  double final_error = 0.0;  // inclination error at the acquisition's last sample, rad
  int end_sample = -1;       // the sample at which the covariance became nonzero
  Mat7 start = Mat7::Zero();
};

// The turning body with world acceleration a_w(t); `evidence(t)` is the qri input.
AcquisitionRun acquire(const AttitudeFilterParams& p,
                       const std::function<Eigen::Vector3d(double)>& a_w,
                       const std::function<bool(double)>& evidence,
                       const std::function<Eigen::Vector3d(double, double)>& expected_sum) {
  const Eigen::Vector3d omega = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();  // 1 rad/s
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(0.6, Eigen::Vector3d(1.0, 2.0, 0.0).normalized()));
  AttitudeFilter f(p);
  AcquisitionRun r;
  for (int k = 0; k <= 4 * 128 && r.end_sample < 0; ++k) {
    const double t = k * kDt;
    const Eigen::Quaterniond q = q0 * Eigen::Quaterniond(Eigen::AngleAxisd(t, omega));
    const Eigen::Vector3d accel = q.conjugate() * (a_w(t) + Eigen::Vector3d(0.0, 0.0, p.gravity));
    const SampleUse use = f.update(omega, &accel, k == 0 ? 0.0 : kDt, evidence(t));
    EXPECT_EQ(use, k == 0 ? SampleUse::kReacquired : SampleUse::kUpdated) << k;
    const double error = inclination_error(f.orientation(), q);
    if (!f.covariance().isZero(0.0)) {
      r.end_sample = k;
      r.start = f.covariance();
    }
    if (k == 0) continue;  // one sample of weight 1e-9: the force of that sample alone
    const Eigen::Vector3d s = expected_sum(t, p.gravity);
    const double closed = std::atan2(s.head<2>().norm(), s.z());
    r.worst = std::max(r.worst, std::abs(error - closed));
    r.largest = std::max(r.largest, closed);
    r.final_error = error;
  }
  return r;
}

TEST(AttitudeAcquisition, InMotionTheTiltIsThatOfTheMeanForceInTheGyroFrame) {
  // a_w: 3 m/s² horizontal sinusoids of periods 0.5 s and 0.25 s (64 and 32 samples), zero at
  // t = 0; S_k is their sampled sum, zero at every whole period: the acquisition ends at 3 s
  // (384 samples) with the exact tilt, although each sample alone is up to 17° off.
  const double w = 2.0 * std::numbers::pi / 0.5;
  auto a_w = [&](double t) {
    return Eigen::Vector3d(3.0 * std::sin(w * t), 3.0 * std::sin(2.0 * w * t), 0.0);
  };
  auto sum = [&](double t, double g) {
    Eigen::Vector3d s = Eigen::Vector3d::Zero();  // a_w(0) = 0: the first sample adds g·1e-9 ẑ
    for (int i = 1; i * kDt <= t + 1e-12; ++i) s += a_w(i * kDt) * kDt;
    return Eigen::Vector3d(s.x(), s.y(), g * (t + kFirstWeight));
  };
  const AttitudeFilterParams p = undelayed();
  const AcquisitionRun r = acquire(
      p, a_w, [](double) { return false; }, sum);
  std::printf(
      "in motion: ends at sample %d; worst |error − closed form| %.2e rad (closed form up "
      "to %.3f°), final inclination error %.2e rad; start vs Riccati %.2e\n",
      r.end_sample, r.worst, r.largest / kDeg, r.final_error,
      scaled_difference(r.start, expected_start(p, false)));
  EXPECT_EQ(r.end_sample, 384);      // acquire_s = 3 s
  EXPECT_GT(r.largest, 1.0 * kDeg);  // the running mean really was off on the way
  // Rounding of the running sums and of FromTwoVectors (measured ~1e-15 rad); 1e-12 asserted.
  EXPECT_LT(r.worst, 1e-12);
  EXPECT_LT(r.final_error, 1e-12);
  // Started in motion: the steady-state loop with the velocity unknown to 1 m/s.
  EXPECT_LT(scaled_difference(r.start, expected_start(p, false)), 1e-10);
}

TEST(AttitudeAcquisition, QuasiStaticSamplesArePreferred) {
  // A constant horizontal 1.2 m/s² for the first 1.5 s, none after; the qri evidence from 1.5 s
  // on. Samples count as quasi-static once the evidence has held quasi_static_min_s (0.5 s: from
  // the sample at 2 s on), and their mean is used once they span quasi_static_min_s (64 samples:
  // from 2 s + 63 dt): the tilt is then exact. Before, and without the evidence, it is that of the
  // mean of all samples: S_k = min(t, 1.5)·a_h.
  const Eigen::Vector3d a_h(1.2, -0.5, 0.0);
  auto a_w = [&](double t) { return t <= 1.5 ? a_h : Eigen::Vector3d::Zero(); };
  auto all = [&](double t, double g) {
    const Eigen::Vector3d s = (std::min(t, 1.5) + kFirstWeight) * a_h;
    return Eigen::Vector3d(s.x(), s.y(), g * (t + kFirstWeight));
  };
  auto preferred = [&](double t, double g) {
    return t >= 2.0 + 63.0 * kDt - 1e-12 ? Eigen::Vector3d(0.0, 0.0, g) : all(t, g);
  };
  const AttitudeFilterParams p = undelayed();
  const AcquisitionRun with = acquire(
      p, a_w, [](double t) { return t > 1.5; }, preferred);
  const AcquisitionRun without = acquire(
      p, a_w, [](double) { return false; }, all);
  const double closed_without =
      std::atan((1.5 + kFirstWeight) * a_h.norm() / ((3.0 + kFirstWeight) * p.gravity));
  std::printf(
      "quasi-static evidence from 1.5 s: final error %.2e rad (worst vs closed form "
      "%.2e); without it %.4f° (closed form %.4f°, worst %.2e)\n",
      with.final_error, with.worst, without.final_error / kDeg, closed_without / kDeg,
      without.worst);
  EXPECT_EQ(with.end_sample, 384);
  EXPECT_EQ(without.end_sample, 384);
  EXPECT_LT(with.worst, 1e-12);
  EXPECT_LT(with.final_error, 1e-12);
  EXPECT_LT(without.worst, 1e-12);
  EXPECT_NEAR(without.final_error, closed_without, 1e-12);
}

TEST(AttitudeAcquisition, AtRestItEndsEarlyAtTheSteadyState) {
  // A static tilted sensor: the rest detector declares rest after rest_min_s (1.5 s = 192
  // intervals of 1/128 s after the first sample), which ends the acquisition before acquire_s;
  // the filter then starts at the loop's steady state (the fixed point of the Riccati equation,
  // integrated in attitude_reference.hpp) with the bias prior and no velocity uncertainty.
  for (const double tau : {1.0, 4.0, 10.0}) {
    AttitudeFilterParams p;
    p.tau_acc = tau;
    p.stuck_time = 0.0;  // noise-free readings are exactly what a frozen sensor reports
    const Eigen::Quaterniond pose(
        Eigen::AngleAxisd(0.3, Eigen::Vector3d(2.0, -1.0, 0.0).normalized()));
    AttitudeFilter f(p);
    int end = -1;
    Mat7 start = Mat7::Zero();
    const Eigen::Vector3d accel = pose.conjugate() * Eigen::Vector3d(0.0, 0.0, p.gravity);
    for (int k = 0; k < 400 && end < 0; ++k) {
      f.update(Eigen::Vector3d::Zero(), &accel, k == 0 ? 0.0 : kDt);
      if (!f.covariance().isZero(0.0)) {
        end = k;
        start = f.covariance();
      }
    }
    const double diff = scaled_difference(start, expected_start(p, true));
    std::printf(
        "tau %.0f s: ends at sample %d at rest; start vs Riccati fixed point %.2e "
        "(scaled); inclination error %.2e rad\n",
        tau, end, diff, inclination_error(f.orientation(), pose));
    EXPECT_EQ(end, 192);
    EXPECT_TRUE(f.at_rest());
    // The closed form against the RK4 fixed point: rounding, ~1e-15 measured; 1e-10 asserted.
    EXPECT_LT(diff, 1e-10);
    EXPECT_LT(inclination_error(f.orientation(), pose), 1e-12);
  }
}

}  // namespace
}  // namespace fusegraph::attitude_test
