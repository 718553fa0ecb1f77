// Properties of the attitude filter against closed forms:
//  - a constant rotation with a consistent accelerometer integrates exactly, with jittered
//    stamps; with the accelerometer lagging the gyro, the steady-state inclination error is the
//    closed-form tilt the lag makes uncompensated, and second-order small compensated;
//  - a late sensor reported at its stamps, by the filter and the smoother; the smoother split at
//    rows lost without a trace.
// The gyro bias at rest: attitude_bias_at_rest_test.cc.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "attitude_filter.hpp"
#include "attitude_sim.hpp"
#include "attitude_smoother.hpp"

namespace fusegraph::attitude_test {
namespace {

using attitude::AttitudeFilter;
using attitude::AttitudeFilterParams;

// q(t) = q0 ⊗ exp(ω t): the body rate is ω at every instant, so every gyro sample is ω, and the
// accelerometer reads q(t − d)⁻¹ (g ẑ) (no dynamic acceleration, no noise) when it lags by d.
// ±30 % jittered stamps at 100 Hz, fed as the node does.
struct RotationRun {
  double worst = 0.0;        // orientation error, the heading the first sample chose taken out, rad
  double tilt0 = 0.0;        // tilt of the first estimate against the truth, rad
  double late = 0.0;         // max inclination error over the last 5 s, rad
  double acquired = -1.0;    // inclination error at the first sample after the acquisition, rad
  double after_first = 0.0;  // max inclination error from the second sample on, rad
  double bias = 0.0;         // |b̂| at the end, rad/s
  Eigen::Vector3d world_rate = Eigen::Vector3d::Zero();  // ω in the world frame, q0·ω
  int samples = 0;
};

// The constant rotation of the smoother tests below: q0 ⊗ exp(ω t), ω = 1 rad/s about `axis`.
Eigen::Quaterniond rotating(const Eigen::Vector3d& axis, double t) {
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1.0, -2.0, 0.5).normalized()));
  return q0 * Eigen::Quaterniond(Eigen::AngleAxisd(t, axis.normalized()));
}

// `latency`: the sensor measures the motion that long before each stamp (both its gyro and its
// accelerometer); the estimate compared with the truth at the stamp is orientation_at_stamp().
RotationRun rotate(const Eigen::Vector3d& axis, double delay, const AttitudeFilterParams& p,
                   double duration, double latency = 0.0) {
  const Eigen::Vector3d omega = axis.normalized() * 1.0;  // 1 rad/s
  const Eigen::Quaterniond q0 =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1.0, -2.0, 0.5).normalized()));
  auto truth = [&](double t) {
    return q0 * Eigen::Quaterniond(Eigen::AngleAxisd(t, axis.normalized()));
  };
  NodeLikeDriver d(p);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> jitter(0.7, 1.3);  // ±30 %
  Eigen::Quaterniond heading = Eigen::Quaterniond::Identity();
  RotationRun r;
  r.world_rate = q0 * omega;
  double t = 0.0;
  while (t <= duration) {
    const Eigen::Quaterniond q = truth(t);
    const Eigen::Vector3d accel =
        truth(t - latency - delay).conjugate() * Eigen::Vector3d(0.0, 0.0, 9.81);
    EXPECT_TRUE(d.feed(t, omega, &accel));
    EXPECT_TRUE(d.filter.initialized());
    const Eigen::Quaterniond est = d.filter.orientation_at_stamp();
    if (r.samples == 0) {
      // The first sample takes the tilt from the accelerometer and keeps an arbitrary heading:
      // the estimate is Rz(ψ) ⊗ q(0), a pure rotation about the world vertical.
      heading = est * q.conjugate();
      r.tilt0 = rotation_vector(heading).head<2>().norm();
      heading = Eigen::Quaterniond(
          Eigen::AngleAxisd(rotation_vector(heading).z(), Eigen::Vector3d::UnitZ()));
    }
    r.worst = std::max(r.worst, angle_between(heading.conjugate() * est, q));
    if (r.samples > 0) {
      r.after_first = std::max(r.after_first, inclination_error(est, q));
    }
    if (r.acquired < 0.0 && !d.filter.covariance().isZero(0.0)) {
      r.acquired = inclination_error(est, q);
    }
    if (t > duration - 5.0) {
      r.late = std::max(r.late, inclination_error(est, q));
    }
    ++r.samples;
    t += 0.01 * jitter(rng);
  }
  r.bias = d.filter.gyro_bias().norm();
  return r;
}

class AttitudeConstantRotation : public ::testing::TestWithParam<Eigen::Vector3d> {};

TEST_P(AttitudeConstantRotation, IntegratesExactlyWithJitteredStamps) {
  AttitudeFilterParams p;
  p.accel_delay = 0.0;   // the accelerometer here has no delay
  p.gyro_latency = 0.0;  // and the sensor is on time
  const RotationRun r = rotate(GetParam(), 0.0, p, 10.0);
  std::printf(
      "ω axis [%.2f %.2f %.2f]: %d samples over 10 s, worst orientation error %.2e rad, "
      "initial tilt %.2e rad, bias %.2e rad/s\n",
      GetParam()(0), GetParam()(1), GetParam()(2), r.samples, r.worst, r.tilt0, r.bias);
  // The acquisition's mean force in the gyro frame is g ẑ exactly, the pseudo-velocity stays 0:
  // nothing but the rounding of ~1000 exponentials and of the mean. Measured ≤ 1e-16 rad
  // (tilt0), ≤ 2.4e-14 rad (worst); asserted 1e-12 and 1e-10.
  EXPECT_LT(r.tilt0, 1e-12);
  EXPECT_LT(r.worst, 1e-10);
  EXPECT_LT(r.bias, 1e-10);  // nothing to learn: nothing learnt
}

// The accelerometer d = 2 ms behind the gyro: in the world frame its force is R(t) R(t − d)ᵀ g ẑ,
// g ẑ turned by |ω|·d about the world-frame rate ω_w = q0·ω (constant). Where the loop settles
// with that force uncompensated, it is vertical: the inclination error is the angle between ẑ
// and Rot(ω_w, |ω| d)·ẑ, ≈ |ω| d sin θ (θ between ω_w and the vertical). Compensated to first
// order, (I − d[ω]×)a, what is left is second order: (|ω| d)²/2 = 2e-6 rad.
double lag_tilt(const Eigen::Vector3d& world_rate, double d) {
  const Eigen::Vector3d lagged =
      Eigen::AngleAxisd(d * world_rate.norm(), world_rate.normalized()) * Eigen::Vector3d::UnitZ();
  return std::atan2(lagged.cross(Eigen::Vector3d::UnitZ()).norm(), lagged.z());
}

TEST_P(AttitudeConstantRotation, CompensatesTheAccelerometerDelay) {
  // 40 s: the loop (ω_n = √2/τ, ζ = 1/√2, decay e^(−t/τ)) has forgotten its start by the last
  // 5 s to e^(−35/4) = 2e-4 of it.
  const double d = 0.002, duration = 40.0;
  AttitudeFilterParams off, on;
  off.accel_delay = 0.0;
  on.accel_delay = d;
  off.gyro_latency = on.gyro_latency = 0.0;  // the sensor is on time, its accelerometer late
  const RotationRun r_off = rotate(GetParam(), d, off, duration);
  const RotationRun r_on = rotate(GetParam(), d, on, duration);
  const double closed = lag_tilt(r_off.world_rate, d);
  std::printf(
      "ω axis [%.2f %.2f %.2f], accelerometer 2 ms late, inclination error over the last 5 s: "
      "%.4e rad uncompensated (closed form %.4e), %.2e rad compensated (bias %.1e rad/s)\n",
      GetParam()(0), GetParam()(1), GetParam()(2), r_off.late, closed, r_on.late, r_on.bias);
  // The closed form up to the loop's leftover transient and second order: measured to 4 digits.
  EXPECT_NEAR(r_off.late, closed, 2e-6 + 0.01 * closed);
  EXPECT_GT(closed, 5e-4);  // the case is not trivial: sin θ ≥ 0.25
  EXPECT_LT(r_on.late, 1e-5);
}

// The acquisition compensates the delay as the loop does: its tilt is right from the start.
// (Until befa03c it averaged the raw force: its tilt was off by lag_tilt() to 4 digits, and the
// filter learnt a spurious bias from that start, 6e-4 rad/s at 10 s, that decayed over minutes.)
TEST_P(AttitudeConstantRotation, TheAcquisitionCompensatesTheDelayToo) {
  const double d = 0.002;
  AttitudeFilterParams on;
  on.accel_delay = d;
  on.gyro_latency = 0.0;
  const RotationRun r = rotate(GetParam(), d, on, 10.0);
  std::printf(
      "ω axis [%.2f %.2f %.2f]: inclination error at the first sample %.3e rad (the "
      "uncompensated lag %.3e), from the second on at most %.2e, after the acquisition "
      "%.2e; bias %.1e rad/s\n",
      GetParam()(0), GetParam()(1), GetParam()(2), r.tilt0, lag_tilt(r.world_rate, d),
      r.after_first, r.acquired, r.bias);
  // Second order, (|ω| d)²/2 = 2e-6 rad. The first sample alone is its raw force (the rate over
  // the interval before it is unknown): the lag tilt, until the next sample outweighs it.
  EXPECT_NEAR(r.tilt0, lag_tilt(r.world_rate, d), 1e-6);
  EXPECT_LT(r.acquired, 1e-5);
  EXPECT_LT(r.after_first, 1e-5);
  EXPECT_LT(r.bias, 1e-10);  // nothing to learn: nothing learnt
}

// The sensor 5 ms late (gyro and accelerometer alike, as a digital low-pass in the IMU makes it):
// the state is the orientation 5 ms ago, off by the rotation |ω|·L = 5e-3 rad at the stamp
// (eq. 5). With gyro_latency = L, orientation_at_stamp() is that state ⊗ exp(ω L), exact for a
// constant rate.
TEST_P(AttitudeConstantRotation, ReportsTheOrientationAtTheStampOfALateSensor) {
  const double latency = 0.005;
  AttitudeFilterParams off, on;
  off.accel_delay = on.accel_delay = 0.0;
  off.gyro_latency = 0.0;
  on.gyro_latency = latency;
  const RotationRun r_off = rotate(GetParam(), 0.0, off, 10.0, latency);
  const RotationRun r_on = rotate(GetParam(), 0.0, on, 10.0, latency);
  std::printf(
      "ω axis [%.2f %.2f %.2f], sensor 5 ms late: inclination error %.4e rad uncompensated "
      "(closed form %.4e), worst orientation error %.2e rad compensated\n",
      GetParam()(0), GetParam()(1), GetParam()(2), r_off.after_first,
      lag_tilt(r_off.world_rate, latency), r_on.worst);
  // Uncompensated, the state is Rz(ψ)·q(t − L): its inclination error is the tilt the lag
  // rotation gives the vertical, lag_tilt() (about |ω|L·sin θ), in closed form.
  const double closed = lag_tilt(r_off.world_rate, latency);
  EXPECT_NEAR(r_off.after_first, closed, 1e-9);
  EXPECT_GT(closed, 1e-3);  // not trivial
  EXPECT_LT(r_on.worst, 1e-10);
}

// The smoother with the same late sensor (100 Hz, 20 s): its tilt is that of the lagged truth
// unless it propagates to the stamp (S5), exactly for a constant rate.
TEST_P(AttitudeConstantRotation, TheSmootherReportsTheOrientationAtTheStampToo) {
  const double latency = 0.005;
  const Eigen::Vector3d omega = GetParam().normalized();  // 1 rad/s
  auto truth = [&](double t) { return rotating(GetParam(), t); };
  double worst[2] = {0.0, 0.0};
  for (int on = 0; on < 2; ++on) {
    AttitudeFilterParams p;
    p.accel_delay = 0.0;
    p.gyro_latency = on != 0 ? latency : 0.0;
    attitude::AttitudeSmoother smoother(p);
    for (int k = 0; k <= 2000; ++k) {
      attitude::AttitudeSmoother::Sample s;
      s.t = 0.01 * k;
      s.gyro = omega;
      s.accel = truth(s.t - latency).conjugate() * Eigen::Vector3d(0.0, 0.0, 9.81);
      s.has_accel = true;
      smoother.add(s);
    }
    smoother.smooth();
    for (int k = 0; k <= 2000; ++k) {
      worst[on] = std::max(worst[on], inclination_error(smoother.estimate(k).orientation,
                                                        truth(smoother.sample(k).t)));
    }
  }
  // Uncompensated: the inclination of the lag rotation, lag_tilt() (as for the filter).
  std::printf(
      "ω axis [%.2f %.2f %.2f], sensor 5 ms late, smoother: worst inclination error "
      "%.4e rad uncompensated, %.2e rad compensated\n",
      GetParam()(0), GetParam()(1), GetParam()(2), worst[0], worst[1]);
  EXPECT_NEAR(worst[0], lag_tilt(rotating(GetParam(), 0.0) * omega, latency), 1e-9);
  EXPECT_LT(worst[1], 1e-9);
}

// Rows lost without a trace in the stamps (a clock set back: 0.5 s of samples dropped, the next
// stamp one regular dt later): the rotation over them is missing from the gyro frame. Marked
// gap_before (the node does so from Tick::dropped), the smoother splits the recording there and
// both segments are exact; unmarked, the zero-phase low-pass blends the two gravity directions
// across the jump.
TEST_P(AttitudeConstantRotation, TheSmootherSplitsAtRowsLostWithoutATraceInTheStamps) {
  const Eigen::Vector3d omega = GetParam().normalized();  // 1 rad/s
  auto truth = [&](double t) { return rotating(GetParam(), t); };
  double worst[2] = {0.0, 0.0};
  for (int marked = 0; marked < 2; ++marked) {
    AttitudeFilterParams p;
    p.accel_delay = p.gyro_latency = 0.0;
    attitude::AttitudeSmoother smoother(p);
    std::vector<double> real_time;
    for (int k = 0; k <= 2000; ++k) {
      const double t_real = 0.01 * k + (k > 1000 ? 0.5 : 0.0);  // 50 rows lost after row 1000
      attitude::AttitudeSmoother::Sample s;
      s.t = 0.01 * k;  // ... and the stamps go on regularly
      s.gyro = omega;
      s.accel = truth(t_real).conjugate() * Eigen::Vector3d(0.0, 0.0, 9.81);
      s.has_accel = true;
      s.gap_before = marked != 0 && k == 1001;
      smoother.add(s);
      real_time.push_back(t_real);
    }
    smoother.smooth();
    for (int k = 0; k <= 2000; ++k) {
      worst[marked] = std::max(
          worst[marked], inclination_error(smoother.estimate(k).orientation, truth(real_time[k])));
    }
  }
  std::printf(
      "ω axis [%.2f %.2f %.2f], 0.5 s of rows lost: worst inclination error %.3e rad "
      "unmarked, %.2e rad marked\n",
      GetParam()(0), GetParam()(1), GetParam()(2), worst[0], worst[1]);
  EXPECT_GT(worst[0], 1e-3);
  EXPECT_LT(worst[1], 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Attitude, AttitudeConstantRotation,
                         ::testing::Values(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0),
                                           Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 2, 3),
                                           Eigen::Vector3d(-2, 1, -0.5)));

}  // namespace
}  // namespace fusegraph::attitude_test
