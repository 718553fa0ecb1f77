// Unit tests of the hybrid filter's F2 (drift filter: forgetting, consistency guard, body-bias
// mode) and F3 (angle filter: skipped updates, exact vs forward-Euler propagation) classes
// (ALGORITHM §9). References are closed forms computed here independently of the classes.
// F1 (the gravity monitor): hybrid_estimators_test.cc.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <random>

#include "angle_filter.hpp"
#include "drift_filter.hpp"
#include "fusegraph/math/kalman.hpp"
#include "fusegraph/math/rotation.hpp"
#include "hybrid_orientation_estimator.hpp"

namespace fusegraph::hybrid {
namespace {

constexpr double kT = 1.0 / 200.0;
// Issue 13 item 3: the F2 consistency guard refuses an update with NIS over nis_max or a bias
// beyond bias_max (state and P left predicted), and after reinflate_s of nothing but such
// refusals re-inflates P to p0.
TEST(DriftFilter, ConsistencyGuardRefusesWildUpdatesAndReinflates) {
  DriftFilterConfig c;
  c.state = DriftState::kBodyBias;
  c.forgetting = Forgetting::kNone;
  c.p0 = 1e-3 * 1e-3;
  c.nis_max = 18.4;
  c.bias_max = 0.0873;
  c.reinflate_s = 2.0;
  DriftFilter f2(c);
  const Eigen::Matrix2d r = Eigen::Matrix2d::Identity() * 1e-6;
  const DriftFilter::Matrix23 e12 = Eigen::Matrix<double, 2, 3>::Identity();
  // Consistent: accepted, as without the guard.
  f2.predict(true, true, kT);
  EXPECT_TRUE(f2.update(Eigen::Vector2d(1e-3, -1e-3), r, e12, 0.0));
  const Eigen::Vector3d x = f2.state();
  const Eigen::Matrix3d p = f2.covariance();
  // A frozen 0.3 rad/s rate: NIS ≈ 0.09 / 2e-6 ≫ 18.4 — refused, state and P unchanged.
  EXPECT_FALSE(f2.update(Eigen::Vector2d(0.3, 0.0), r, e12, 1.0));
  EXPECT_GT(f2.nis(), 1e4);
  EXPECT_TRUE(f2.state().isApprox(x));
  EXPECT_TRUE(f2.covariance().isApprox(p));
  EXPECT_EQ(f2.consistency_refused(), 1);
  EXPECT_EQ(f2.refused(), 0);  // not counted as a numerical refusal
  // Still refused 1.9 s later; at 2 s of nothing but refusals P is re-inflated to p0.
  EXPECT_FALSE(f2.update(Eigen::Vector2d(0.3, 0.0), r, e12, 2.9));
  EXPECT_EQ(f2.reinflations(), 0);
  EXPECT_FALSE(f2.update(Eigen::Vector2d(0.3, 0.0), r, e12, 3.0));
  EXPECT_EQ(f2.reinflations(), 1);
  EXPECT_DOUBLE_EQ(f2.covariance()(0, 0), c.p0);
  // A bias beyond bias_max is refused even when the NIS allows it (wide P).
  DriftFilterConfig wide = c;
  wide.p0 = 1.0;
  DriftFilter g2(wide);
  EXPECT_FALSE(g2.update(Eigen::Vector2d(0.3, 0.0), r, e12, 0.0));
  EXPECT_LT(g2.nis(), 18.4);
  EXPECT_TRUE(g2.update(Eigen::Vector2d(0.05, 0.0), r, e12, 0.1));
  EXPECT_NEAR(g2.state()(0), 0.05, 1e-5);
}

TEST(DriftFilter, SeedForgettingDrivesGainToIdentity) {
  DriftFilterConfig c;
  c.sigma_f = 0.05;
  DriftFilter f2(c);
  const Eigen::Matrix2d r = Eigen::Matrix2d::Identity() * 1e-8;
  const DriftFilter::Matrix23 e12 = Eigen::Matrix<double, 2, 3>::Identity();
  for (int k = 0; k < 200; ++k) {  // converge: P ≪ σ_f²
    f2.predict(true, true, kT);
    f2.update(Eigen::Vector2d(0.01, -0.02), r, e12);
  }
  const Eigen::Matrix2d p_before = f2.covariance().topLeftCorner<2, 2>();
  f2.predict(false, true, kT);  // γ_f = 0: P⁻ = P + Q + σ_f² I
  const Eigen::Matrix2d p_pred =
      p_before + (c.q_d * kT + c.sigma_f * c.sigma_f) * Eigen::Matrix2d::Identity();
  EXPECT_TRUE((f2.covariance().topLeftCorner<2, 2>().isApprox(p_pred, 1e-12)));
  f2.update(Eigen::Vector2d(0.05, 0.03), r, e12);
  const Eigen::Matrix2d k_ref = p_pred * (p_pred + r).inverse();
  EXPECT_TRUE((f2.gain().topRows<2>().isApprox(k_ref, 1e-10)));
  const Eigen::Matrix2d k_used = f2.gain().topRows<2>();
  EXPECT_LT((k_used - Eigen::Matrix2d::Identity()).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_NEAR(f2.state()(0), 0.05, 1e-6);  // the first measurement is taken nearly as is
}

TEST(DriftFilter, MildForgettingScalesWithOffRunAndInflationIsBounded) {
  DriftFilterConfig c;
  c.forgetting = Forgetting::kMild;
  c.q_d = 1e-6;
  c.p0 = 1e-6;
  DriftFilter f2(c);
  const double p0 = f2.covariance()(0, 0);
  for (int k = 0; k < 30; ++k) f2.predict(true, false, kT);  // 30 samples with QRI = 0
  const double before = f2.covariance()(0, 0);
  EXPECT_NEAR(before, p0 + 30 * c.q_d * kT, 1e-15);
  f2.predict(false, true, kT);  // Q_F = m·q_d·T·L_off with L_off = 30
  EXPECT_NEAR(f2.covariance()(0, 0), before + c.q_d * kT + c.mild_factor * c.q_d * kT * 30, 1e-15);
  EXPECT_NEAR(f2.covariance()(1, 1), f2.covariance()(0, 0), 1e-18);
  // Seed forgetting with σ_f² ≫ p_max: the diagonal stops at p_max.
  c.forgetting = Forgetting::kSeed;
  c.p_max = 1e-3;
  f2.configure(c);
  f2.predict(false, true, kT);
  EXPECT_NEAR(f2.covariance()(0, 0), c.p_max, 1e-15);
}

TEST(DriftFilter, BodyBiasModeObservesTheBiasThroughChangingAttitude) {
  DriftFilterConfig c;
  c.state = DriftState::kBodyBias;
  DriftFilter f2(c);
  const Eigen::Vector3d bias(0.01, -0.02, 0.015);
  std::mt19937_64 rng(9);
  std::normal_distribution<double> noise(0.0, 1e-3);
  const Eigen::Matrix2d r = Eigen::Matrix2d::Identity() * 1e-6;
  for (int k = 0; k < 4000; ++k) {
    const Eigen::Vector3d th(0.6 * std::sin(k * 0.003), 0.5 * std::cos(k * 0.002), 0.0);
    const auto e12 = rotation::euler_rate_rows_12<double>(th);
    f2.predict(true, true, kT);
    f2.update(e12 * bias + Eigen::Vector2d(noise(rng), noise(rng)), r, e12);
  }
  EXPECT_LT((f2.state() - bias).norm(), 2e-3);
  EXPECT_TRUE((kalman::is_symmetric_positive_definite(f2.covariance())));
}

AngleFilterConfig angle_config(Propagation prop) {
  AngleFilterConfig c;
  c.propagation = prop;
  return c;
}

TEST(AngleFilter, UpdateSkippedWhenGammaThetaIsZero) {
  HybridConfig hc;
  HybridOrientationEstimator est(hc);
  est.initialize(Eigen::Vector3d(0.1, -0.2, 0.3), Eigen::Vector3d::Zero());
  HybridInput in;
  in.gyro = Eigen::Vector3d(0.2, -0.1, 0.05);
  in.accel = Eigen::Vector3d(1, 2, 9);  // would move the tilt a lot if used
  in.qri = false;
  in.stamp = 7.0;  // the first stamp: no dt yet, nothing propagates
  EXPECT_EQ(est.step(in).dt, 0.0);
  const Eigen::Vector3d th = est.output().euler;
  const Eigen::Matrix2d p = est.output().p_theta;
  EXPECT_TRUE(th.isApprox(Eigen::Vector3d(0.1, -0.2, 0.3), 1e-12));
  in.stamp += kT;
  const auto& o = est.step(in);
  EXPECT_NEAR(o.dt, kT, 1e-12);
  EXPECT_FALSE(o.gamma_theta);
  EXPECT_FALSE(o.gamma_d);
  // Reference: pure exact propagation and P⁻ = P + T²[(EΣ_ωEᵀ)_12 + P_d + σ_fl² I], T = dt.
  const Eigen::Quaterniond q_ref =
      rotation::propagate_attitude<double>(rotation::euler_to_quaternion<double>(th), in.gyro, kT);
  EXPECT_TRUE(o.euler.isApprox(rotation::quaternion_to_euler<double>(q_ref), 1e-12));
  const auto e = rotation::euler_rate_matrix<double>(th);
  const Eigen::Matrix<double, 2, 3> e12 = e.topRows<2>();
  const auto& ac = est.angle_filter().config();
  const double pd = est.drift_filter().config().p0 + est.drift_filter().config().q_d * kT;
  Eigen::Matrix2d q = e12 * ac.sigma_gyro * e12.transpose();
  q.diagonal().array() += pd + ac.sigma_floor * ac.sigma_floor;
  EXPECT_TRUE(o.p_theta.isApprox(p + kT * kT * q, 1e-12));
  EXPECT_EQ(o.nis, 0.0);
}

TEST(AngleFilter, ExactPropagationMatchesClosedFormRotationEulerDoesNot) {
  // Constant body rate 10 rad/s about a tilted axis for 0.5 s: q(t) = q0 ⊗ exp(ω t) exactly.
  const Eigen::Vector3d omega = 10.0 * Eigen::Vector3d(0.3, 0.5, 0.8).normalized();
  ExactAngleFilter exact(angle_config(Propagation::kExact));
  EulerAngleFilter euler(angle_config(Propagation::kEuler));
  const Eigen::Vector3d th0(0.1, 0.2, 0.0);
  exact.initialize(th0);
  euler.initialize(th0);
  for (int k = 0; k < 100; ++k) {
    exact.predict(omega, rotation::euler_rate_matrix<double>(exact.euler()),
                  Eigen::Matrix2d::Zero(), kT, kT * kT);
    euler.predict(omega, rotation::euler_rate_matrix<double>(euler.euler()),
                  Eigen::Matrix2d::Zero(), kT, kT * kT);
  }
  const Eigen::Quaterniond truth =
      rotation::euler_to_quaternion<double>(th0) * rotation::quaternion_exp<double>(omega * 0.5);
  EXPECT_LT(exact.quaternion().angularDistance(truth), 1e-9);
  EXPECT_GT(euler.quaternion().angularDistance(truth), 0.01) << "forward Euler drifts at 10 rad/s";
  EXPECT_TRUE(rotation::is_unit(exact.quaternion()));
}

TEST(AngleFilter, PitchThroughNinetyDegrees) {
  // Rotation about the body y axis at 1 rad/s from pitch 0 through ±90° (documented behaviour).
  const Eigen::Vector3d omega(0, 1.0, 0);
  ExactAngleFilter exact(angle_config(Propagation::kExact));
  EulerAngleFilter euler(angle_config(Propagation::kEuler));
  for (int k = 1; k <= 400; ++k) {  // 2 rad: past 90°
    const auto step = [&](auto& f) {
      f.predict(omega, rotation::euler_rate_matrix<double>(f.euler()), Eigen::Matrix2d::Zero(), kT,
                kT * kT);
      const Eigen::Vector3d f_b =
          9.81 * rotation::gravity_direction<double>(Eigen::Vector3d(0, k * kT, 0));
      f.update(f_b, rotation::tilt_jacobian<double>(f.euler(), 9.81));
      ASSERT_TRUE(f.euler().allFinite());
      ASSERT_TRUE(f.covariance().allFinite());
      ASSERT_LE(std::abs(f.euler()(1)), std::numbers::pi / 2 + 1e-12);
    };
    step(exact);
    step(euler);
    if (HasFatalFailure()) return;
    const Eigen::Quaterniond truth =
        rotation::quaternion_exp<double>(Eigen::Vector3d(omega * (k * kT)));
    ASSERT_LT(exact.quaternion().angularDistance(truth), 2e-3) << "k=" << k;
  }
  EXPECT_LE(std::abs(euler.euler()(1)), rotation::kMaxPitch + 1e-12) << "seed mode holds at 89°";
}

TEST(AngleFilter, TrigFromRotationMatrixMatchesEulerTrig) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(-3.1, 3.1), up(-1.55, 1.55);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d e(u(rng), i % 10 == 0 ? (i % 20 == 0 ? 1.5706 : -1.5703) : up(rng),
                            u(rng));
    const auto r = rotation::euler_to_matrix<double>(e);
    const auto a = rotation::roll_pitch_trig(r);
    const auto b = rotation::roll_pitch_trig<double>(rotation::matrix_to_euler<double>(r));
    ASSERT_NEAR(a.s1, b.s1, 1e-9);
    ASSERT_NEAR(a.c1, b.c1, 1e-9);
    ASSERT_NEAR(a.s2, b.s2, 1e-12);
    ASSERT_NEAR(a.c2, b.c2, 1e-12);
  }
}

TEST(AngleFilter, ExactModeUpdateKeepsQuaternionAndEulerConsistent) {
  // The F3 correction is applied by rotating q (no rebuild from angles); the ZYX angles of the
  // new q must equal θ⁻ + K·(θ_a − θ⁻) exactly.
  ExactAngleFilter f(angle_config(Propagation::kExact));
  f.initialize(Eigen::Vector3d(0.4, -0.3, 2.0));
  std::mt19937_64 rng(4);
  std::normal_distribution<double> n(0.0, 0.05);
  for (int k = 0; k < 500; ++k) {
    f.predict(Eigen::Vector3d(n(rng), n(rng), n(rng)) * 20.0,
              rotation::euler_rate_matrix<double>(f.trig()), Eigen::Matrix2d::Zero(), kT, kT * kT);
    const Eigen::Vector2d before = f.euler().head<2>();
    const Eigen::Vector2d tilt(0.4 + n(rng), -0.3 + n(rng));
    const Eigen::Vector3d f_b =
        9.81 * rotation::gravity_direction<double>(Eigen::Vector3d(tilt(0), tilt(1), 0.0));
    ASSERT_TRUE(f.update(f_b, rotation::tilt_jacobian<double>(f.trig(), 9.81)));
    // The innovation is taken from f and q⁻ without forming the angles: it must still be
    // tilt(f) − θ⁻.
    ASSERT_NEAR(f.innovation()(0), rotation::wrap_angle(tilt(0) - before(0)), 1e-12);
    ASSERT_NEAR(f.innovation()(1), tilt(1) - before(1), 1e-12);
    const Eigen::Vector2d expected = before + f.gain() * f.innovation();
    ASSERT_NEAR(f.euler()(0), expected(0), 1e-12);
    ASSERT_NEAR(f.euler()(1), expected(1), 1e-12);
    const Eigen::Vector3d from_q = rotation::quaternion_to_euler<double>(f.quaternion());
    ASSERT_NEAR(from_q(0), f.euler()(0), 1e-9) << "k=" << k;
    ASSERT_NEAR(from_q(1), f.euler()(1), 1e-9);
    ASSERT_NEAR(from_q(2), f.euler()(2), 1e-9);
  }
}
}  // namespace
}  // namespace fusegraph::hybrid
