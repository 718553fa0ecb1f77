// Tests of fusegraph/math/kalman.hpp: Joseph form against the textbook form, skipped and
// row-switched updates, SPD checks, the seed's estimation-theory results in closed form (ALGORITHM
// §2.3, §4.1), and no heap allocation on the hot path for dynamic sizes.
#define EIGEN_RUNTIME_NO_MALLOC
#include "fusegraph/math/kalman.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

namespace {

using namespace fusegraph::kalman;

template <int N>
Eigen::Matrix<double, N, N> random_spd(std::mt19937_64& rng, int n = N) {
  std::normal_distribution<double> d(0, 1);
  Eigen::Matrix<double, N, N> a(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) a(i, j) = d(rng);
  Eigen::Matrix<double, N, N> s = a * a.transpose();
  s.diagonal().array() += 0.5;
  return s;
}

template <int R, int C>
Eigen::Matrix<double, R, C> random_matrix(std::mt19937_64& rng, int r = R, int c = C) {
  std::normal_distribution<double> d(0, 1);
  Eigen::Matrix<double, R, C> a(r, c);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < c; ++j) a(i, j) = d(rng);
  return a;
}

TEST(Kalman, JosephUpdateEqualsStandardFormAndStaysSymmetric) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::Matrix<double, 4, 1> x = random_matrix<4, 1>(rng);
    Eigen::Matrix4d p = random_spd<4>(rng);
    const Eigen::Matrix<double, 2, 4> h = random_matrix<2, 4>(rng);
    const Eigen::Matrix2d r = random_spd<2>(rng);
    const Eigen::Vector2d y = random_matrix<2, 1>(rng);
    // Textbook: K = P Hᵀ (H P Hᵀ + R)⁻¹, x + K(y − Hx), (I − KH)P.
    const Eigen::Matrix2d s = h * p * h.transpose() + r;
    const Eigen::Matrix<double, 4, 2> k = p * h.transpose() * s.inverse();
    const Eigen::Vector4d x_ref = x + k * (y - h * x);
    const Eigen::Matrix4d p_ref = (Eigen::Matrix4d::Identity() - k * h) * p;
    const double nis_ref = (y - h * x).dot(s.inverse() * (y - h * x));

    KalmanWorkspace<4, 2> ws;
    ASSERT_TRUE(ws.update(x, p, y, h, r));
    EXPECT_LT((x - x_ref).norm(), 1e-10);
    EXPECT_LT((p - p_ref).norm(), 1e-10 * p_ref.norm());
    EXPECT_EQ((p - p.transpose()).norm(), 0.0);
    EXPECT_TRUE(is_symmetric_positive_definite(p));
    EXPECT_NEAR(ws.nis(), nis_ref, 1e-9 * std::max(1.0, nis_ref));
    EXPECT_LT((ws.S() - s).norm(), 1e-12 * s.norm());
    EXPECT_LT((ws.gain() - k).norm(), 1e-10);
    EXPECT_EQ(ws.active_rows(), 2);
  }
}

// With the optimal gain the Joseph form also equals P⁻ − K S Kᵀ (a third, independent form).
TEST(Kalman, JosephEqualsPMinusKSKt) {
  std::mt19937_64 rng(12);
  Eigen::Matrix3d p = random_spd<3>(rng);
  const Eigen::Matrix3d p0 = p;
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  const Eigen::Matrix<double, 1, 3> h(1.0, -2.0, 0.5);
  const Eigen::Matrix<double, 1, 1> r(0.3);
  KalmanWorkspace<3, 1> ws;
  ASSERT_TRUE(ws.update(x, p, Eigen::Matrix<double, 1, 1>(1.0), h, r));
  const double s = (h * p0 * h.transpose())(0, 0) + 0.3;
  const Eigen::Vector3d k = p0 * h.transpose() / s;
  EXPECT_LT((p - (p0 - k * s * k.transpose())).norm(), 1e-12);
}

TEST(Kalman, PredictWithInputMatchesDirectFormula) {
  std::mt19937_64 rng(13);
  Eigen::Matrix<double, 3, 1> x = random_matrix<3, 1>(rng);
  Eigen::Matrix3d p = random_spd<3>(rng);
  const Eigen::Matrix3d phi = random_matrix<3, 3>(rng);
  const Eigen::Matrix<double, 3, 2> gamma = random_matrix<3, 2>(rng);
  const Eigen::Vector2d u(0.7, -1.2);
  const Eigen::Matrix3d q = random_spd<3>(rng);
  const Eigen::Vector3d x_ref = phi * x + gamma * u;
  const Eigen::Matrix3d p_ref = phi * p * phi.transpose() + q;
  KalmanWorkspace<3, 1> ws;
  ws.predict(x, p, phi, gamma, u, q);
  EXPECT_LT((x - x_ref).norm(), 1e-13);
  EXPECT_LT((p - p_ref).norm(), 1e-12);
  EXPECT_EQ((p - p.transpose()).norm(), 0.0);
}

TEST(Kalman, SkippedUpdateLeavesThePrediction) {
  std::mt19937_64 rng(14);
  Eigen::Vector2d x(1.0, 2.0);
  Eigen::Matrix2d p = random_spd<2>(rng);
  const Eigen::Matrix2d phi = (Eigen::Matrix2d() << 1, 0.1, 0, 1).finished();
  const Eigen::Matrix2d q = 0.01 * Eigen::Matrix2d::Identity();
  KalmanWorkspace<2, 1> ws;
  ws.predict(x, p, phi, q);
  const Eigen::Vector2d x_pred = x;
  const Eigen::Matrix2d p_pred = p;
  ws.skip();
  EXPECT_EQ(x, x_pred);
  EXPECT_EQ(p, p_pred);
  EXPECT_EQ(ws.active_rows(), 0);
  EXPECT_EQ(ws.nis(), 0.0);
  // Row-switched update with an empty mask is the same skip.
  ws.innovation().setConstant(5.0);
  EXPECT_TRUE(
      ws.update_rows(x, p, Eigen::Matrix<double, 1, 2>(1, 0), Eigen::Matrix<double, 1, 1>(1), 0u));
  EXPECT_EQ(x, x_pred);
  EXPECT_EQ(p, p_pred);
  // An update that would be skipped approaches as R → ∞.
  Eigen::Vector2d x2 = x_pred;
  Eigen::Matrix2d p2 = p_pred;
  ASSERT_TRUE(ws.update(x2, p2, Eigen::Matrix<double, 1, 1>(10.0),
                        Eigen::Matrix<double, 1, 2>(1, 0), Eigen::Matrix<double, 1, 1>(1e12)));
  EXPECT_LT((x2 - x_pred).norm(), 1e-10);
  EXPECT_LT((p2 - p_pred).norm(), 1e-10);
}

TEST(Kalman, RowSwitchedUpdateEqualsReducedModel) {
  std::mt19937_64 rng(15);
  for (unsigned mask = 1; mask < 16; ++mask) {
    Eigen::Matrix<double, 6, 1> x = random_matrix<6, 1>(rng);
    Eigen::Matrix<double, 6, 6> p = random_spd<6>(rng);
    const Eigen::Matrix<double, 4, 6> h = random_matrix<4, 6>(rng);
    const Eigen::Matrix4d r = random_spd<4>(rng);
    const Eigen::Vector4d y = random_matrix<4, 1>(rng);
    // Reference: a dynamic-size filter on the selected rows only.
    std::vector<int> rows;
    for (int i = 0; i < 4; ++i)
      if (mask & (1u << i)) rows.push_back(i);
    const int na = static_cast<int>(rows.size());
    Eigen::MatrixXd ha(na, 6), ra(na, na);
    Eigen::VectorXd ya(na);
    for (int a = 0; a < na; ++a) {
      ha.row(a) = h.row(rows[a]);
      ya[a] = y[rows[a]];
      for (int b = 0; b < na; ++b) ra(a, b) = r(rows[a], rows[b]);
    }
    Eigen::VectorXd x_ref = x;
    Eigen::MatrixXd p_ref = p;
    KalmanWorkspace<Eigen::Dynamic, Eigen::Dynamic> ref(6, na);
    ASSERT_TRUE(ref.update(x_ref, p_ref, ya, ha, ra));

    KalmanWorkspace<6, 4> ws;
    ws.innovation() = y - h * x;
    ASSERT_TRUE(ws.update_rows(x, p, h, r, mask));
    EXPECT_LT((x - x_ref).norm(), 1e-10) << mask;
    EXPECT_LT((p - p_ref).norm(), 1e-10 * p_ref.norm()) << mask;
    EXPECT_NEAR(ws.nis(), ref.nis(), 1e-9 * std::max(1.0, ref.nis()));
    EXPECT_EQ(ws.active_rows(), na);
  }
}

TEST(Kalman, RefusesNonSpdInnovationCovarianceAndNaN) {
  Eigen::Vector2d x(1, 2);
  Eigen::Matrix2d p = Eigen::Matrix2d::Identity();
  const Eigen::Matrix<double, 1, 2> h(1, 0);
  KalmanWorkspace<2, 1> ws;
  // S = 1 + (−2) < 0.
  EXPECT_FALSE(
      ws.update(x, p, Eigen::Matrix<double, 1, 1>(3.0), h, Eigen::Matrix<double, 1, 1>(-2.0)));
  EXPECT_FALSE(ws.ok());
  EXPECT_EQ(x, Eigen::Vector2d(1, 2));
  EXPECT_EQ(p, Eigen::Matrix2d::Identity());
  EXPECT_FALSE(ws.update(x, p, Eigen::Matrix<double, 1, 1>(std::nan("")), h,
                         Eigen::Matrix<double, 1, 1>(1.0)));
  EXPECT_EQ(x, Eigen::Vector2d(1, 2));
  EXPECT_TRUE(p.allFinite());
}

TEST(Kalman, SpdCheck) {
  EXPECT_TRUE(is_symmetric_positive_definite(Eigen::Matrix2d::Identity()));
  EXPECT_TRUE(is_symmetric_positive_definite((Eigen::Matrix2d() << 2, 1, 1, 2).finished()));
  EXPECT_FALSE(
      is_symmetric_positive_definite((Eigen::Matrix2d() << 1, 2, 2, 1).finished()));  // indefinite
  EXPECT_FALSE(
      is_symmetric_positive_definite((Eigen::Matrix2d() << 1, 1, 1, 1).finished()));  // singular
  EXPECT_FALSE(
      is_symmetric_positive_definite((Eigen::Matrix2d() << 2, 1, 0, 2).finished()));  // asymmetric
  EXPECT_FALSE(is_symmetric_positive_definite((Eigen::Matrix2d() << 1, 0, 0, -1e-3).finished()));
  EXPECT_FALSE(
      is_symmetric_positive_definite((Eigen::Matrix2d() << std::nan(""), 0, 0, 1).finished()));
  EXPECT_FALSE(is_symmetric_positive_definite(Eigen::MatrixXd(2, 3)));
  EXPECT_TRUE(
      is_symmetric_positive_definite(Eigen::MatrixXd(Eigen::MatrixXd::Identity(5, 5) * 1e-3)));
}

// Seed "estimation theory": two independent measurements (ALGORITHM §2.3).
TEST(Fusion, ScalarWeightedMeanClosedForm) {
  const ScalarEstimate a{10.0, 4.0}, b{13.0, 2.0};
  const ScalarEstimate e = fuse(a, b);
  EXPECT_DOUBLE_EQ(e.value, 2.0 / 6.0 * 10.0 + 4.0 / 6.0 * 13.0);  // = 12
  EXPECT_DOUBLE_EQ(e.variance, 8.0 / 6.0);
  // The seed's two criteria: closer to the less noisy one, and smaller variance than either.
  EXPECT_LT(std::abs(e.value - b.value), std::abs(e.value - a.value));
  EXPECT_LT(e.variance, std::min(a.variance, b.variance));
  // Equal variances: the plain average, variance halved (the seed's 0.5/0.5 channel fusion).
  const ScalarEstimate eq = fuse({1.0, 3.0}, {2.0, 3.0});
  EXPECT_DOUBLE_EQ(eq.value, 1.5);
  EXPECT_DOUBLE_EQ(eq.variance, 1.5);
}

TEST(Fusion, MultivariateMatchesSeedFormulaAndInformationForm) {
  std::mt19937_64 rng(16);
  for (int trial = 0; trial < 20; ++trial) {
    GaussianEstimate<3> a{random_matrix<3, 1>(rng), random_spd<3>(rng)};
    GaussianEstimate<3> b{random_matrix<3, 1>(rng), random_spd<3>(rng)};
    GaussianEstimate<3> e;
    ASSERT_TRUE(fuse(a, b, e));
    const Eigen::Matrix3d sum_inv = (a.covariance + b.covariance).inverse();
    // Seed: y_e = C_B (C_A + C_B)⁻¹ y_A + C_A (C_A + C_B)⁻¹ y_B.
    const Eigen::Vector3d seed = b.covariance * sum_inv * a.mean + a.covariance * sum_inv * b.mean;
    EXPECT_LT((e.mean - seed).norm(), 1e-10);
    // Information form: P = (P_A⁻¹ + P_B⁻¹)⁻¹, y = P (P_A⁻¹ y_A + P_B⁻¹ y_B).
    const Eigen::Matrix3d info = (a.covariance.inverse() + b.covariance.inverse()).inverse();
    EXPECT_LT((e.covariance - info).norm(), 1e-10 * info.norm());
    const Eigen::Vector3d info_mean =
        info * (a.covariance.inverse() * a.mean + b.covariance.inverse() * b.mean);
    EXPECT_LT((e.mean - info_mean).norm(), 1e-9);
    EXPECT_EQ((e.covariance - e.covariance.transpose()).norm(), 0.0);
  }
}

// The seed's first-order example x_{k+1} = a x_k + u_k + w_k, y_k = x_k + v_k.
TEST(Kalman, FirstOrderExampleGainLimits) {
  const Eigen::Matrix<double, 1, 1> one(1.0);
  auto gain_after_one_step = [&](double p_prior, double r) {
    Eigen::Matrix<double, 1, 1> x(0.0), p(p_prior);
    KalmanWorkspace<1, 1> ws;
    EXPECT_TRUE(
        ws.update(x, p, Eigen::Matrix<double, 1, 1>(1.0), one, Eigen::Matrix<double, 1, 1>(r)));
    return ws.gain()(0, 0);
  };
  // K_n = σx²/(σx² + σy²): → 1 when the prediction is much less certain, → 0 when much more.
  EXPECT_NEAR(gain_after_one_step(1.0, 1e-9), 1.0, 1e-8);
  EXPECT_NEAR(gain_after_one_step(1.0, 1e9), 0.0, 1e-8);
  EXPECT_DOUBLE_EQ(gain_after_one_step(3.0, 1.0), 0.75);

  // The KF update is the seed's weighted mean of prediction and measurement.
  {
    const double a = 0.9, u = 0.2, q = 0.05, r = 0.4;
    Eigen::Matrix<double, 1, 1> x(1.0), p(0.3);
    KalmanWorkspace<1, 1> ws;
    ws.predict(x, p, Eigen::Matrix<double, 1, 1>(a), Eigen::Matrix<double, 1, 1>(1.0),
               Eigen::Matrix<double, 1, 1>(u), Eigen::Matrix<double, 1, 1>(q));
    const ScalarEstimate pred{a * 1.0 + u, a * a * 0.3 + q};
    EXPECT_NEAR(x(0), pred.value, 1e-15);
    EXPECT_NEAR(p(0, 0), pred.variance, 1e-15);
    const double y = 1.7;
    ASSERT_TRUE(
        ws.update(x, p, Eigen::Matrix<double, 1, 1>(y), one, Eigen::Matrix<double, 1, 1>(r)));
    const ScalarEstimate fused = fuse(pred, {y, r});
    EXPECT_NEAR(x(0), fused.value, 1e-14);
    EXPECT_NEAR(p(0, 0), fused.variance, 1e-15);
  }

  // Q = 0, a = 1 (a constant): P_n = P0 R/(R + n P0), K_n = P0/(R + n P0) ~ 1/n → 0.
  {
    const double p0 = 2.0, r = 0.5;
    Eigen::Matrix<double, 1, 1> x(0.0), p(p0);
    KalmanWorkspace<1, 1> ws;
    for (int n = 1; n <= 10000; ++n) {
      ws.predict(x, p, one, Eigen::Matrix<double, 1, 1>(0.0));
      ASSERT_TRUE(
          ws.update(x, p, Eigen::Matrix<double, 1, 1>(1.0), one, Eigen::Matrix<double, 1, 1>(r)));
      const double k_ref = p0 / (r + n * p0);
      ASSERT_NEAR(ws.gain()(0, 0), k_ref, 1e-12 * k_ref) << n;
      ASSERT_NEAR(p(0, 0), p0 * r / (r + n * p0), 1e-12) << n;
    }
    EXPECT_NEAR(ws.gain()(0, 0) * 10000, 1.0, 1e-4);
    EXPECT_NEAR(x(0), 10000 * p0 / (r + 10000 * p0), 1e-10);  // running mean of the ones, shrunk
  }
}

TEST(Kalman, DynamicSizesDoNotAllocateAfterConstruction) {
  std::mt19937_64 rng(17);
  const int n = 5, m = 2;
  Eigen::VectorXd x = random_matrix<Eigen::Dynamic, 1>(rng, n, 1);
  Eigen::MatrixXd p = random_spd<Eigen::Dynamic>(rng, n);
  const Eigen::MatrixXd phi = random_matrix<Eigen::Dynamic, Eigen::Dynamic>(rng, n, n) * 0.3;
  const Eigen::MatrixXd gamma = Eigen::MatrixXd::Identity(n, n);
  const Eigen::VectorXd u = random_matrix<Eigen::Dynamic, 1>(rng, n, 1);
  const Eigen::MatrixXd q = random_spd<Eigen::Dynamic>(rng, n);
  const Eigen::MatrixXd h = random_matrix<Eigen::Dynamic, Eigen::Dynamic>(rng, m, n);
  const Eigen::MatrixXd r = random_spd<Eigen::Dynamic>(rng, m);
  const Eigen::VectorXd y = random_matrix<Eigen::Dynamic, 1>(rng, m, 1);
  // Reference run with allocation allowed.
  Eigen::VectorXd x_ref = x;
  Eigen::MatrixXd p_ref = p;
  {
    const Eigen::MatrixXd pp = phi * p_ref * phi.transpose() + q;
    const Eigen::VectorXd xp = phi * x_ref + gamma * u;
    const Eigen::MatrixXd s = h * pp * h.transpose() + r;
    const Eigen::MatrixXd k = pp * h.transpose() * s.inverse();
    x_ref = xp + k * (y - h * xp);
    p_ref = (Eigen::MatrixXd::Identity(n, n) - k * h) * pp;
  }
  KalmanWorkspace<Eigen::Dynamic, Eigen::Dynamic> ws(n, m);
  Eigen::internal::set_is_malloc_allowed(false);
  ws.predict(x, p, phi, gamma, u, q);
  const bool ok = ws.update(x, p, y, h, r);
  Eigen::internal::set_is_malloc_allowed(true);
  ASSERT_TRUE(ok);
  EXPECT_LT((x - x_ref).norm(), 1e-9);
  EXPECT_LT((p - p_ref).norm(), 1e-9 * p_ref.norm());
}

}  // namespace
