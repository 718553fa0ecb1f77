// Tests of fusegraph/math/linear_system.hpp: exact discretisation and Van Loan against closed
// forms.
#include "fusegraph/math/linear_system.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using namespace fusegraph::linear_system;

TEST(LinearSystem, ExpmOfSkewIsRodriguesRotation) {
  const Eigen::Vector3d axis = Eigen::Vector3d(1, -2, 0.5).normalized();
  const double angle = 1.3;
  Eigen::Matrix3d k;
  k << 0, -axis[2], axis[1], axis[2], 0, -axis[0], -axis[1], axis[0], 0;
  const Eigen::MatrixXd e = matrix_exponential(angle * k);
  const Eigen::Matrix3d rodrigues =
      Eigen::Matrix3d::Identity() + std::sin(angle) * k + (1 - std::cos(angle)) * k * k;
  EXPECT_LT((e - rodrigues).norm(), 1e-14);
}

TEST(LinearSystem, ExpmMatchesTaylorSeries) {
  Eigen::MatrixXd m(3, 3);
  m << 0.1, -0.4, 0.2, 0.3, -0.2, 0.05, -0.1, 0.25, 0.15;
  Eigen::MatrixXd sum = Eigen::MatrixXd::Identity(3, 3), term = sum;
  for (int i = 1; i < 30; ++i) {
    term = term * m / i;
    sum += term;
  }
  EXPECT_LT((matrix_exponential(m) - sum).norm(), 1e-15);
}

TEST(LinearSystem, DoubleIntegratorDiscretisation) {
  Eigen::MatrixXd a(2, 2), b(2, 1);
  a << 0, 1, 0, 0;
  b << 0, 1;
  const double t = 0.1;
  const DiscreteModel d = discretize(a, b, t);
  Eigen::Matrix2d phi;
  phi << 1, t, 0, 1;
  EXPECT_LT((d.phi - phi).norm(), 1e-15);
  EXPECT_NEAR(d.gamma(0, 0), t * t / 2, 1e-16);
  EXPECT_NEAR(d.gamma(1, 0), t, 1e-16);
}

TEST(LinearSystem, FirstOrderLagDiscretisation) {
  // ẋ = −x/τ + u/τ: Φ = e^{−T/τ}, Γ = 1 − e^{−T/τ}.
  const double tau = 0.7, t = 0.05;
  Eigen::MatrixXd a(1, 1), b(1, 1);
  a << -1 / tau;
  b << 1 / tau;
  const DiscreteModel d = discretize(a, b, t);
  EXPECT_NEAR(d.phi(0, 0), std::exp(-t / tau), 1e-15);
  EXPECT_NEAR(d.gamma(0, 0), 1 - std::exp(-t / tau), 1e-15);
  // Q_d = q τ/2 (1 − e^{−2T/τ}).
  Eigen::MatrixXd qc(1, 1);
  qc << 3.0;
  EXPECT_NEAR(van_loan_process_noise(a, qc, t)(0, 0), 3.0 * tau / 2 * (1 - std::exp(-2 * t / tau)),
              1e-14);
}

TEST(LinearSystem, VanLoanDoubleIntegratorClosedForm) {
  Eigen::MatrixXd a(2, 2), qc(2, 2);
  a << 0, 1, 0, 0;
  const double q = 2.5;
  qc << 0, 0, 0, q;
  for (double t : {0.001, 0.01, 0.1, 1.0}) {
    const Eigen::MatrixXd qd = van_loan_process_noise(a, qc, t);
    Eigen::Matrix2d ref;
    ref << t * t * t / 3, t * t / 2, t * t / 2, t;
    ref *= q;
    EXPECT_LT((qd - ref).norm(), 1e-13 * std::max(1.0, ref.norm())) << t;
    EXPECT_EQ(qd(0, 1), qd(1, 0));
  }
}

TEST(LinearSystem, NoInputAndBadArguments) {
  Eigen::MatrixXd a(2, 2);
  a << -1, 0.5, 0, -2;
  const DiscreteModel d = discretize(a, Eigen::MatrixXd(2, 0), 0.1);
  EXPECT_EQ(d.gamma.cols(), 0);
  EXPECT_LT((d.phi - matrix_exponential(a * 0.1)).norm(), 1e-15);
  EXPECT_THROW(discretize(a, Eigen::MatrixXd::Ones(3, 1), 0.1), std::invalid_argument);
  EXPECT_THROW(discretize(a, Eigen::MatrixXd::Ones(2, 1), 0.0), std::invalid_argument);
  EXPECT_THROW(discretize(a, Eigen::MatrixXd::Ones(2, 1), std::nan("")), std::invalid_argument);
  EXPECT_THROW(discretize(Eigen::MatrixXd::Ones(2, 3), Eigen::MatrixXd::Ones(2, 1), 0.1),
               std::invalid_argument);
  EXPECT_THROW(van_loan_process_noise(a, Eigen::MatrixXd::Identity(3, 3), 0.1),
               std::invalid_argument);
}

}  // namespace
