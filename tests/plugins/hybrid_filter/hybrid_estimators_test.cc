// Unit tests of the hybrid filter's F1 class, the gravity monitor (ALGORITHM §9): gate, rest
// re-seeding, debounce and switches, gyro gate and vector test, a frozen sensor. References are
// closed forms computed here independently of the class. F2 and F3:
// hybrid_drift_angle_filter_test.cc.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <random>

#include "gravity_monitor.hpp"

namespace fusegraph::hybrid {
namespace {

constexpr double kT = 1.0 / 200.0;

// Debounce of `debounce` samples of kT (the monitor counts durations in seconds).
GravityMonitorConfig monitor_config(int debounce) {
  GravityMonitorConfig c = GravityMonitorConfig::seed();
  c.debounce_s = debounce * kT;
  return c;
}

TEST(GravityMonitor, GateAcceptsGHatAndRejectsTenSigma) {
  GravityMonitor f1(monitor_config(1));
  const Eigen::Vector3d up(0.3, -0.2, 0.9);
  const Eigen::Vector3d dir = up.normalized();
  // ‖a‖ = ĝ: e = 0, always inside the zone.
  const auto& a = f1.step(9.80665 * dir, nullptr, kT, kT);
  EXPECT_TRUE(a.raw);
  EXPECT_DOUBLE_EQ(a.innovation, 0.0);
  // Closed-form S of the next step: P_g⁻ + σ_‖a‖² + σ_qs².
  const auto& c = f1.config();
  const double s = f1.p_g() + c.q_g * kT + c.sigma_norm * c.sigma_norm + c.sigma_qs * c.sigma_qs;
  const double g_hat = f1.output().g_hat;
  const auto& b = f1.step((g_hat + 10.0 * std::sqrt(s)) * dir, nullptr, kT, kT);
  EXPECT_NEAR(b.s, s, 1e-15);
  EXPECT_FALSE(b.raw);
  EXPECT_FALSE(b.qri);
  EXPECT_DOUBLE_EQ(b.g_hat, g_hat) << "a rejected sample must not move ĝ";
  // Just inside / just outside κ·√S.
  const double s2 = f1.p_g() + c.q_g * kT + c.sigma_norm * c.sigma_norm + c.sigma_qs * c.sigma_qs;
  EXPECT_TRUE(f1.step((g_hat + 0.99 * c.kappa * std::sqrt(s2)) * dir, nullptr, kT, kT).raw);
  const double g2 = f1.output().g_hat;
  const double s3 = f1.p_g() + c.q_g * kT + c.sigma_norm * c.sigma_norm + c.sigma_qs * c.sigma_qs;
  EXPECT_FALSE(f1.step((g2 - 1.01 * c.kappa * std::sqrt(s3)) * dir, nullptr, kT, kT).raw);
}

// Rest re-seeding (ALGORITHM §13.6, issue 10 item 4): a ĝ walked off to 8.44 m/s² (BROAD trial 25)
// rejects a true rest at ‖a‖ = 9.85 forever under the seed's tests (e = 1.41 m/s² against a gate
// of κ√S ≈ 0.43 m/s²). With the defaults the rest detector holds after rest.min_duration of
// stillness; the sample is then quasi-static, ĝ becomes the low-passed ‖a‖ (exactly 9.85 for a
// constant input) and QRI follows after the debounce.
TEST(GravityMonitor, RestReseedsAStaleGravityEstimate) {
  const Eigen::Vector3d a = 9.85 * Eigen::Vector3d(0.1, -0.2, 0.97).normalized();
  const Eigen::Vector3d w(0.004, -0.003, 0.002);  // a gyro bias, well under 2 °/s
  GravityMonitorConfig robust;
  robust.gravity = 8.44;
  GravityMonitorConfig seed = GravityMonitorConfig::seed();
  seed.gravity = 8.44;
  GravityMonitor f_robust(robust), f_seed(seed);
  double first_qri = -1.0;
  for (int k = 0; k <= 1000; ++k) {  // 5 s
    const double dt = k == 0 ? 0.0 : kT;
    EXPECT_FALSE(f_seed.step(a, &w, dt, kT).qri) << "the seed's tests reject the rest, k = " << k;
    if (f_robust.step(a, &w, dt, kT).qri && first_qri < 0.0) first_qri = k * kT;
  }
  // Stillness counts from the second sample (the first starts the low-pass); the rest holds once
  // it covers min_duration, QRI once the forced accepts cover the debounce (to half a sample).
  const double expected = robust.rest.min_duration + kT + robust.debounce_s - 0.5 * kT;
  EXPECT_NEAR(first_qri, expected, 1.5 * kT);
  EXPECT_NEAR(f_robust.output().g_hat, 9.85, 1e-9);
  EXPECT_EQ(f_robust.rest_reseeds(), 1);
  EXPECT_TRUE(f_robust.output().rest);
}

TEST(GravityMonitor, ScalarKalmanUpdateMatchesClosedForm) {
  GravityMonitor f1(monitor_config(1));
  const auto& c = f1.config();
  double g = c.gravity, p = c.p0;
  const double r = c.sigma_norm * c.sigma_norm + c.sigma_qs * c.sigma_qs;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.02);
  for (int k = 0; k < 500; ++k) {
    const double m = 9.79 + noise(rng);
    f1.step(Eigen::Vector3d(0, 0, m), nullptr, kT, kT);
    const double pp = p + c.q_g * kT, s = pp + r, e = m - g;
    if (e * e <= c.kappa * c.kappa * s) {
      g += pp / s * e;
      p = (1.0 - pp / s) * pp;
    } else {
      p = pp;
    }
    ASSERT_NEAR(f1.output().g_hat, g, 1e-12);
    ASSERT_NEAR(f1.p_g(), p, 1e-15);
  }
  EXPECT_NEAR(f1.output().g_hat, 9.79, 0.02);
}

TEST(GravityMonitor, DebounceAndForgettingTriggerOnlyOnZeroToOne) {
  for (int debounce : {1, 4, 10}) {
    GravityMonitor f1(monitor_config(debounce));
    std::mt19937_64 rng(11);
    std::bernoulli_distribution accept(0.8);
    int run = 0, transitions = 0;
    bool prev_qri = false;
    for (int k = 0; k < 5000; ++k) {
      const bool ok = accept(rng);
      const double norm = ok ? f1.output().g_hat : f1.output().g_hat + 3.0;  // 3 m/s² ≫ κ√S
      const auto& o = f1.step(Eigen::Vector3d(norm, 0, 0), nullptr, kT, kT);
      run = ok ? run + 1 : 0;
      const bool qri = run >= debounce;  // independent re-statement of the debounce rule
      ASSERT_EQ(o.raw, ok);
      ASSERT_EQ(o.qri, qri) << "k=" << k;
      ASSERT_EQ(o.gamma_f, !(qri && !prev_qri)) << "γ_f = 0 exactly on QRI 0→1, k=" << k;
      transitions += qri && !prev_qri;
      prev_qri = qri;
    }
    EXPECT_GT(transitions, 100);
  }
}

TEST(GravityMonitor, ForgettingNeedsLongEnoughDynamicSpellWhenAsked) {
  auto c = monitor_config(1);
  c.forget_min_off_s = 5 * kT;
  GravityMonitor f1(c);
  const double g = c.gravity;
  auto run = [&](bool ok) {
    return f1.step(Eigen::Vector3d(0, 0, ok ? g : g + 3.0), nullptr, kT, kT);
  };
  for (int k = 0; k < 10; ++k) run(false);
  EXPECT_FALSE(run(true).gamma_f);  // 10 ≥ 5 off samples
  for (int k = 0; k < 3; ++k) run(false);
  EXPECT_TRUE(run(true).gamma_f);  // only 3
}

TEST(GravityMonitor, GyroGateAndVectorTest) {
  auto c = monitor_config(1);
  c.gyro_gate = 1.5;
  c.vector_test = true;
  GravityMonitor f1(c);
  const Eigen::Vector3d still = Eigen::Vector3d::Zero();
  for (int k = 0; k < 50; ++k) f1.step(Eigen::Vector3d(0, 0, 9.80665), &still, kT, kT);
  EXPECT_TRUE(f1.output().raw);
  const Eigen::Vector3d fast(0, 2.0, 0);
  EXPECT_FALSE(f1.step(Eigen::Vector3d(0, 0, 9.80665), &fast, kT, kT).raw) << "gyro gate";
  // Rotated specific force with ‖a‖ = g: passes the norm test, fails the vector test.
  const Eigen::Vector3d tilted = 9.80665 * Eigen::Vector3d(0.3, 0, 1).normalized();
  const auto& o = f1.step(tilted, &still, kT, kT);
  EXPECT_FALSE(o.raw);
  EXPECT_GT(o.mahalanobis, c.vector_threshold);
  // Lock-out guard: held still in the new pose for longer than `lockout_s`, the norm test decides.
  c.lockout_s = 20 * kT;
  f1.configure(c);
  for (int k = 0; k < 50; ++k) f1.step(Eigen::Vector3d(0, 0, 9.80665), &still, kT, kT);
  for (int k = 0; k < 40; ++k) f1.step(tilted, &still, kT, kT);
  EXPECT_TRUE(f1.output().raw);
  EXPECT_EQ(f1.lockouts(), 1);
}

// Issue 13 item 6: with the default gyro gate and no gyro connected (the node passes null), the
// gate is off and the norm test and debounce decide; a connected gyro's NaN sample still fails it.
TEST(GravityMonitor, GyroGateIsOffWithoutAGyro) {
  GravityMonitor f1{GravityMonitorConfig{}};
  ASSERT_GT(f1.config().gyro_gate, 0.0);
  const Eigen::Vector3d a(0, 0, 9.80665);
  int qri = 0;
  for (int k = 0; k < 100; ++k) qri += f1.step(a, nullptr, k == 0 ? 0.0 : kT, kT).qri;
  // Debounce 50 ms: the first sample has no dt and covers nothing, each later one 5 ms, so the
  // accepts cover 50 ms (to half a sample) from index 10 on.
  EXPECT_EQ(qri, 100 - 10);
  const Eigen::Vector3d nan_gyro = Eigen::Vector3d::Constant(std::nan(""));
  EXPECT_FALSE(f1.step(a, &nan_gyro, kT, kT).raw);
}

// Issue 13 item 3: a frozen sensor (every channel repeated bit for bit) reads as rest with a
// biased gyro. With stuck_s, it is not quasi-static once frozen that long, and the first fresh
// reading re-acquires: û is re-seeded instead of locking the vector test out for lockout_s.
TEST(GravityMonitor, FrozenSensorIsNotQuasiStaticAndItsEndReacquires) {
  auto c = monitor_config(1);
  c.gyro_gate = 1.5;
  c.vector_test = true;
  c.stuck_s = 20 * kT;
  GravityMonitor f1(c);
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 0.01);
  const auto noisy = [&](const Eigen::Vector3d& v) {
    return Eigen::Vector3d(v.x() + n(rng), v.y() + n(rng), v.z() + n(rng));
  };
  const Eigen::Vector3d g(0, 0, 9.80665);
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  for (int k = 0; k < 100; ++k) {
    w = noisy(Eigen::Vector3d::Zero()) * 0.1;
    f1.step(noisy(g), &w, kT, kT);
  }
  EXPECT_TRUE(f1.output().raw);
  // Frozen for 1 s with a 0.3 rad/s reading: û turns by 0.3 rad meanwhile.
  const Eigen::Vector3d frozen_a = noisy(g), frozen_w(0.3, 0.0, 0.0);
  int raw_after_stuck_s = 0;
  for (int k = 0; k < 200; ++k) {
    const bool raw = f1.step(frozen_a, &frozen_w, kT, kT).raw;
    if (k > 21) raw_after_stuck_s += raw;
  }
  EXPECT_EQ(raw_after_stuck_s, 0);
  EXPECT_EQ(f1.stuck_runs(), 1);
  // Fresh readings again, level: accepted within the debounce (û re-seeded, no lock-out).
  int raw = 0;
  for (int k = 0; k < 20; ++k) {
    w = noisy(Eigen::Vector3d::Zero()) * 0.1;
    raw += f1.step(noisy(g), &w, kT, kT).raw;
  }
  EXPECT_GE(raw, 18);
  EXPECT_EQ(f1.lockouts(), 0);
  EXPECT_EQ(GravityMonitorConfig{}.stuck_s, 0.0);  // off by default
}

}  // namespace
}  // namespace fusegraph::hybrid
