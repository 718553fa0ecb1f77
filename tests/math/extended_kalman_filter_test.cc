// Tests of fusegraph/math/extended_kalman_filter.hpp: Jet Jacobians against analytic Jacobians and
// central finite differences; the EKF on a linear model equals the linear KF; Q_k = F_u U F_uᵀ +
// Q' (seed EKF slide, ALGORITHM §6.3).
#include "fusegraph/math/extended_kalman_filter.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <random>

namespace {

using fusegraph::ExtendedKalmanFilter;

// A unicycle with range–bearing measurements: nonlinear in both f and h.
struct Unicycle {
  static constexpr int kStates = 4, kInputs = 2, kMeasurements = 2;
  double dt = 0.1;
  template <typename T>
  Eigen::Matrix<T, 4, 1> f(const Eigen::Matrix<T, 4, 1>& x, const Eigen::Matrix<T, 2, 1>& u) const {
    using std::cos;
    using std::sin;
    return {x[0] + T(dt) * x[2] * cos(x[3]), x[1] + T(dt) * x[2] * sin(x[3]), x[2] + T(dt) * u[0],
            x[3] + T(dt) * u[1] * u[1] * x[2]};
  }
  template <typename T>
  Eigen::Matrix<T, 2, 1> h(const Eigen::Matrix<T, 4, 1>& x) const {
    using std::atan2;
    using std::sqrt;
    return {sqrt(x[0] * x[0] + x[1] * x[1]), atan2(x[1], x[0])};
  }
};

using Ekf = ExtendedKalmanFilter<Unicycle>;

TEST(ExtendedKalmanFilter, JetJacobiansEqualAnalyticAndFiniteDifferences) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> d(-2, 2);
  const Unicycle m;
  for (int trial = 0; trial < 100; ++trial) {
    const Ekf::StateVector x(d(rng), d(rng), d(rng), d(rng));
    const Ekf::InputVector u(d(rng), d(rng));
    Ekf::StateVector fx;
    Ekf::StateMatrix f_x;
    Ekf::InputJacobian f_u;
    Ekf::propagate_with_jacobians(m, x, u, fx, f_x, f_u);
    EXPECT_LT((fx - m.f<double>(x, u)).norm(), 1e-15);
    // Analytic.
    Ekf::StateMatrix ax = Ekf::StateMatrix::Identity();
    ax(0, 2) = m.dt * std::cos(x[3]);
    ax(0, 3) = -m.dt * x[2] * std::sin(x[3]);
    ax(1, 2) = m.dt * std::sin(x[3]);
    ax(1, 3) = m.dt * x[2] * std::cos(x[3]);
    ax(3, 2) = m.dt * u[1] * u[1];
    Ekf::InputJacobian au = Ekf::InputJacobian::Zero();
    au(2, 0) = m.dt;
    au(3, 1) = 2 * m.dt * u[1] * x[2];
    EXPECT_LT((f_x - ax).norm(), 1e-14);
    EXPECT_LT((f_u - au).norm(), 1e-14);
    // Central finite differences.
    const double h = 1e-6;
    for (int j = 0; j < 4; ++j) {
      Ekf::StateVector dx = Ekf::StateVector::Zero();
      dx[j] = h;
      const Ekf::StateVector col = (m.f<double>(x + dx, u) - m.f<double>(x - dx, u)) / (2 * h);
      EXPECT_LT((col - f_x.col(j)).norm(), 1e-8);
    }
    for (int j = 0; j < 2; ++j) {
      Ekf::InputVector du = Ekf::InputVector::Zero();
      du[j] = h;
      const Ekf::StateVector col = (m.f<double>(x, u + du) - m.f<double>(x, u - du)) / (2 * h);
      EXPECT_LT((col - f_u.col(j)).norm(), 1e-8);
    }
    Ekf::MeasVector hx;
    Ekf::MeasJacobian h_x;
    Ekf::measure_with_jacobian(m, x, hx, h_x);
    const double r2 = x[0] * x[0] + x[1] * x[1];
    Ekf::MeasJacobian ah = Ekf::MeasJacobian::Zero();
    ah(0, 0) = x[0] / std::sqrt(r2);
    ah(0, 1) = x[1] / std::sqrt(r2);
    ah(1, 0) = -x[1] / r2;
    ah(1, 1) = x[0] / r2;
    EXPECT_LT((h_x - ah).norm(), 1e-12 * std::max(1.0, ah.norm()));
  }
}

TEST(ExtendedKalmanFilter, PredictUsesSeedNoiseFormAndUpdateIsJoseph) {
  Ekf ekf;
  Ekf::StateMatrix p0 = Ekf::StateMatrix::Identity() * 0.2;
  p0(0, 1) = p0(1, 0) = 0.05;
  const Ekf::StateVector x0(1.0, 0.5, 0.8, 0.3);
  ekf.reset(x0, p0);
  const Ekf::InputVector u(0.1, 0.7);
  const Ekf::InputMatrix uc = (Ekf::InputMatrix() << 0.04, 0.0, 0.0, 0.09).finished();
  const Ekf::StateMatrix qp = Ekf::StateMatrix::Identity() * 1e-3;
  ASSERT_TRUE(ekf.predict(u, uc, qp));
  const Ekf::StateMatrix fx = ekf.transition_jacobian();
  const Ekf::InputJacobian fu = ekf.input_jacobian();
  const Ekf::StateMatrix q = fu * uc * fu.transpose() + qp;
  EXPECT_LT((ekf.process_noise() - q).norm(), 1e-16);
  const Ekf::StateMatrix p_pred = fx * p0 * fx.transpose() + q;
  EXPECT_LT((ekf.covariance() - p_pred).norm(), 1e-14);
  EXPECT_LT((ekf.state() - Unicycle().f<double>(x0, u)).norm(), 1e-15);

  // Update: textbook EKF equations with H_x at x⁻.
  const Ekf::StateVector xp = ekf.state();
  const Ekf::MeasVector y(1.3, 0.6);
  const Ekf::MeasMatrix r = Ekf::MeasMatrix::Identity() * 0.01;
  ASSERT_TRUE(ekf.update(y, r));
  const Ekf::MeasJacobian h = ekf.measurement_jacobian();
  const Ekf::MeasMatrix s = h * p_pred * h.transpose() + r;
  const Eigen::Matrix<double, 4, 2> k = p_pred * h.transpose() * s.inverse();
  const Ekf::StateVector x_ref = xp + k * (y - Unicycle().h<double>(xp));
  EXPECT_LT((ekf.state() - x_ref).norm(), 1e-12);
  EXPECT_LT((ekf.covariance() - (Ekf::StateMatrix::Identity() - k * h) * p_pred).norm(), 1e-12);
  EXPECT_EQ((ekf.covariance() - ekf.covariance().transpose()).norm(), 0.0);
  EXPECT_GT(ekf.diagnostics().nis(), 0.0);
}

// A linear model through the EKF must give the linear Kalman filter's numbers exactly.
struct Linear {
  static constexpr int kStates = 2, kInputs = 1, kMeasurements = 1;
  template <typename T>
  Eigen::Matrix<T, 2, 1> f(const Eigen::Matrix<T, 2, 1>& x, const Eigen::Matrix<T, 1, 1>& u) const {
    return {x[0] + T(0.1) * x[1], T(0.95) * x[1] + T(0.1) * u[0]};
  }
  template <typename T>
  Eigen::Matrix<T, 1, 1> h(const Eigen::Matrix<T, 2, 1>& x) const {
    return Eigen::Matrix<T, 1, 1>(x[0]);
  }
};

TEST(ExtendedKalmanFilter, LinearModelEqualsLinearKalmanFilter) {
  ExtendedKalmanFilter<Linear> ekf;
  Eigen::Vector2d x(0.5, -0.2);
  Eigen::Matrix2d p = Eigen::Matrix2d::Identity();
  ekf.reset(x, p);
  const Eigen::Matrix2d phi = (Eigen::Matrix2d() << 1, 0.1, 0, 0.95).finished();
  const Eigen::Vector2d gamma(0, 0.1);
  const Eigen::Matrix<double, 1, 2> h(1, 0);
  const Eigen::Matrix<double, 1, 1> uc(0.3), r(0.05);
  const Eigen::Matrix2d qp = Eigen::Matrix2d::Identity() * 1e-4;
  fusegraph::kalman::KalmanWorkspace<2, 1> kf;
  std::mt19937_64 rng(22);
  std::normal_distribution<double> n(0, 1);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Matrix<double, 1, 1> u(n(rng));
    const Eigen::Matrix<double, 1, 1> y(n(rng));
    ASSERT_TRUE(ekf.predict(u, uc, qp));
    kf.predict(x, p, phi, gamma, u, Eigen::Matrix2d(gamma * uc * gamma.transpose() + qp));
    if (k % 3 != 0) {
      ASSERT_TRUE(ekf.update(y, r));
      ASSERT_TRUE(kf.update(x, p, y, h, r));
    } else {
      ekf.skip();
      kf.skip();
    }
    ASSERT_LT((ekf.state() - x).norm(), 1e-12);
    ASSERT_LT((ekf.covariance() - p).norm(), 1e-12);
  }
}

TEST(ExtendedKalmanFilter, RefusesNonFinitePrediction) {
  Ekf ekf;
  const Ekf::StateVector x0(1, 1, 1, 1);
  ekf.reset(x0, Ekf::StateMatrix::Identity());
  EXPECT_FALSE(ekf.predict(Ekf::InputVector(std::nan(""), 0), Ekf::InputMatrix::Identity(),
                           Ekf::StateMatrix::Zero()));
  EXPECT_FALSE(ekf.last_predict_ok());
  EXPECT_EQ(ekf.state(), x0);
  EXPECT_EQ(ekf.covariance(), Ekf::StateMatrix::Identity());
}

}  // namespace
