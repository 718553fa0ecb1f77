// ErrorCovariance (error_covariance.hpp) against dense 7×7 products: propagate() with a
// Transition accumulated over several samples against F_N ⋯ F_1 P (F_N ⋯ F_1)ᵀ,
// add_process_noise() against a numerical integration of ∫ Φ Q_c Φᵀ over the samples,
// condition_on_velocity() / condition_on_bias() against the dense Joseph-form Kalman update.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "attitude_filter.hpp"
#include "attitude_reference.hpp"
#include "error_covariance.hpp"

namespace fusegraph::attitude_test {
namespace {

using attitude::AttitudeFilterParams;
using attitude::ErrorCovariance;

// ---------------------------------------------------------------------------------------------
// ErrorCovariance

// A random covariance with the filter's scales (δv in m/s, ε in rad, δb in rad/s) and full
// correlations: D (L Lᵀ + I) D.
Mat7 random_covariance(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Mat7 l;
  for (int i = 0; i < 7; ++i) {
    for (int j = 0; j < 7; ++j) l(i, j) = n(rng);
  }
  Vec7 d;
  d << 0.3, 0.2, 2e-3, 3e-3, 1e-3, 2e-3, 4e-4;
  // Symmetrised so that it is symmetric exactly: d_i·x·d_j and d_j·x·d_i round differently.
  const Mat7 p = d.asDiagonal() * (l * l.transpose() + Mat7::Identity()) * d.asDiagonal();
  return 0.5 * (p + p.transpose());
}

ErrorCovariance blocks_of(const Mat7& p) {
  ErrorCovariance c;
  c.vv = p.block<2, 2>(0, 0);
  c.ve = p.block<2, 2>(0, 2);
  c.vb = p.block<2, 3>(0, 4);
  c.ee = p.block<2, 2>(2, 2);
  c.eb = p.block<2, 3>(2, 4);
  c.bb = p.block<3, 3>(4, 4);
  return c;
}

// max |a_ij − b_ij| / √(b_ii b_jj): each entry against its own scale.
double scaled_difference(const Mat7& a, const Mat7& b) {
  double worst = 0.0;
  for (int i = 0; i < 7; ++i) {
    for (int j = 0; j < 7; ++j) {
      worst = std::max(worst, std::abs(a(i, j) - b(i, j)) / std::sqrt(b(i, i) * b(j, j)));
    }
  }
  return worst;
}

// exp(A h) by its Taylor series to 12 terms (not assuming A³ = 0).
Mat7 dense_exp(const Mat7& a, double h) {
  Mat7 sum = Mat7::Identity(), term = Mat7::Identity();
  for (int k = 1; k <= 12; ++k) {
    term = term * a * (h / k);
    sum += term;
  }
  return sum;
}

struct Samples {
  std::vector<double> dt;
  std::vector<Mat7> a;
  double total = 0.0;
};

// n samples of 2-15 ms each at a random attitude.
Samples random_samples(std::mt19937_64& rng, int n, double gravity) {
  std::uniform_real_distribution<double> dt_of(0.002, 0.015);
  std::normal_distribution<double> g(0.0, 1.0);
  Samples s;
  for (int k = 0; k < n; ++k) {
    const Eigen::Quaterniond q = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized();
    s.dt.push_back(dt_of(rng));
    s.a.push_back(error_dynamics(gravity, q.toRotationMatrix()));
    s.total += s.dt.back();
  }
  return s;
}

ErrorCovariance::Transition transition_of_samples(const Samples& s, double gravity) {
  ErrorCovariance::Transition f;
  for (std::size_t k = 0; k < s.dt.size(); ++k) {
    // the first two rows of R: −C_k/dt, read back from A_k's ε rows
    f.append(s.dt[k], gravity, -s.a[k].block<2, 3>(2, 4));
  }
  return f;
}

TEST(AttitudeErrorCovariance, PropagateIsTheDenseProductOverTheSamples) {
  const double g = 9.81;
  std::mt19937_64 rng(31);
  double worst_f = 0.0, worst_p = 0.0, worst_asym = 0.0;
  for (const int n : {1, 2, 3, 7, 25}) {
    for (int trial = 0; trial < 20; ++trial) {
      const Samples s = random_samples(rng, n, g);
      const ErrorCovariance::Transition f = transition_of_samples(s, g);
      Mat7 dense = Mat7::Identity();
      for (std::size_t k = 0; k < s.dt.size(); ++k) dense = dense_exp(s.a[k], s.dt[k]) * dense;
      // The Transition's blocks are those of the dense product.
      Mat7 from_blocks = Mat7::Identity();
      from_blocks(0, 3) = f.d;
      from_blocks(1, 2) = -f.d;
      from_blocks.block<2, 3>(0, 4) = f.e;
      from_blocks.block<2, 3>(2, 4) = f.c;
      worst_f = std::max(worst_f,
                         (from_blocks - dense).cwiseAbs().maxCoeff() / dense.cwiseAbs().maxCoeff());
      const Mat7 p = random_covariance(rng);
      ErrorCovariance c = blocks_of(p);
      c.propagate(f);
      const Mat7 expected = dense * p * dense.transpose();
      const Mat7 got = c.full();
      worst_p = std::max(worst_p, scaled_difference(got, expected));
      worst_asym = std::max(worst_asym, (got - got.transpose()).cwiseAbs().maxCoeff());
    }
  }
  std::printf(
      "Transition vs dense product %.2e; F P Fᵀ block-wise vs dense %.2e (scaled); "
      "asymmetry %.1e\n",
      worst_f, worst_p, worst_asym);
  // Both are the same products in another order: rounding of sums of ≤ 25 terms, ~1e-15
  // measured; 1e-12 asserted. The full matrix is built from one copy of each block.
  EXPECT_LT(worst_f, 1e-12);
  EXPECT_LT(worst_p, 1e-12);
  EXPECT_EQ(worst_asym, 0.0);
}

// ∫₀ᵀ Φ(T, s) Q_c Φ(T, s)ᵀ ds over the samples by the midpoint rule with m points per sample,
// Φ(T, s) = F_n ⋯ F_{j+1} exp(A_j (t_j − s)).
Mat7 midpoint_noise(const Samples& s, const Mat7& qc, int m) {
  const std::size_t n = s.dt.size();
  std::vector<Mat7> after(n, Mat7::Identity());
  for (std::size_t j = n - 1; j-- > 0;) {
    after[j] = after[j + 1] * dense_exp(s.a[j + 1], s.dt[j + 1]);
  }
  Mat7 q = Mat7::Zero();
  for (std::size_t j = 0; j < n; ++j) {
    const double h = s.dt[j] / m;
    for (int i = 0; i < m; ++i) {
      const Mat7 phi = after[j] * dense_exp(s.a[j], (i + 0.5) * h);
      q += h * phi * qc * phi.transpose();
    }
  }
  return q;
}

// The midpoint rule's error is −(h²/24)·∫f'' + O(h⁴): with m and 2m points, (4·M_2m − M_m)/3
// cancels the h² term (Richardson extrapolation), exact for integrands of degree ≤ 3.
Mat7 integrated_noise(const Samples& s, const Mat7& qc, int m) {
  return (4.0 * midpoint_noise(s, qc, 2 * m) - midpoint_noise(s, qc, m)) / 3.0;
}

TEST(AttitudeErrorCovariance, ProcessNoiseIsTheIntegralOverTheInterval) {
  const double g = 9.81;
  const AttitudeFilterParams defaults;
  const double q_tilt = defaults.gyro_noise * defaults.gyro_noise;
  const double q_bias = defaults.bias_random_walk * defaults.bias_random_walk;
  std::mt19937_64 rng(32);
  double worst_tilt = 0.0, worst_bias = 0.0, worst_neglected = 0.0, bound_ratio = 0.0;
  for (const int n : {1, 2, 5}) {
    for (int trial = 0; trial < 5; ++trial) {
      const Samples s = random_samples(rng, n, g);
      ErrorCovariance c;  // zero: what is added is Q itself
      c.add_process_noise(s.total, g, q_tilt, 1.0, q_bias, 1.0);
      const Mat7 closed = c.full();
      Mat7 qc_tilt = Mat7::Zero(), qc_bias = Mat7::Zero();
      qc_tilt(2, 2) = qc_tilt(3, 3) = q_tilt;
      qc_bias.bottomRightCorner<3, 3>() = q_bias * Eigen::Matrix3d::Identity();
      const Mat7 tilt = integrated_noise(s, qc_tilt, 16);
      const Mat7 bias = integrated_noise(s, qc_bias, 16);
      // The tilt noise through the double integrator: exact in the closed form.
      Mat7 closed_tilt = closed;
      closed_tilt.bottomRightCorner<3, 3>().setZero();
      for (int i = 0; i < 4; ++i) {
        for (int j = 0; j < 4; ++j) {
          worst_tilt = std::max(worst_tilt, std::abs(closed_tilt(i, j) - tilt(i, j)) /
                                                std::sqrt(tilt(i, i) * tilt(j, j)));
        }
      }
      EXPECT_EQ(closed_tilt.rightCols<3>().cwiseAbs().maxCoeff(), 0.0);
      // The bias random walk: its own block is q_b·T exactly; its coupling into ε and δv over
      // the interval (−½ R_xy q_b T² and smaller) is what the closed form leaves out.
      worst_bias =
          std::max(worst_bias, (closed.bottomRightCorner<3, 3>() - bias.bottomRightCorner<3, 3>())
                                       .cwiseAbs()
                                       .maxCoeff() /
                                   (q_bias * s.total));
      const Mat7 full = tilt + bias;
      const double neglected = scaled_difference(closed, full);
      worst_neglected = std::max(worst_neglected, neglected);
      // Its scaled size is at most that of Q_eb against √(Q_ee Q_bb): ½ T √(q_b/q_ε) (|R_ij| ≤ 1).
      bound_ratio = std::max(bound_ratio, neglected / (0.5 * s.total * std::sqrt(q_bias / q_tilt)));
    }
  }
  std::printf(
      "process noise: tilt part vs the integral %.2e, bias block %.2e; the "
      "neglected bias coupling %.2e scaled (%.2f of ½T√(q_b/q_ε))\n",
      worst_tilt, worst_bias, worst_neglected, bound_ratio);
  // The ε columns of exp(A h) are linear in h (A² has zero ε columns): the tilt integrand is
  // quadratic in s, the extrapolated rule exact for it, and the closed form must agree to
  // rounding (measured ~1e-15; 1e-12 asserted). (The plain midpoint rule with m points is off by
  // exactly 1/(4m²) in Q_vv, its ∫s² term: 1.6e-6 for m = 400.)
  EXPECT_LT(worst_tilt, 1e-12);
  EXPECT_LT(worst_bias, 1e-12);  // a constant integrand: exact to rounding
  // The neglected coupling is below its bound and, with the defaults and T ≤ 0.075 s, below
  // 0.01 of the entries' scale (measured ~2e-3): one interval's increment, against a
  // covariance whose tilt and bias variances are ~10⁴ intervals' worth.
  EXPECT_LE(bound_ratio, 1.0 + 1e-6);
  EXPECT_LT(worst_neglected, 0.01);
}

TEST(AttitudeErrorCovariance, ProcessNoiseStopsAtTheCaps) {
  const double g = 9.81, t = 0.02, q = 1e-8, qb = 3e-10;
  ErrorCovariance c;
  c.ee(0, 0) = 2.0;  // one tilt variance at its cap: no tilt noise on either axis
  c.ee(1, 1) = 0.5;
  c.bb.diagonal() << 2.0, 0.5, 1.0;  // at, below, at the bias cap
  const Mat7 before = c.full();
  c.add_process_noise(t, g, q, 2.0, qb, 1.0);
  Mat7 expected = before;
  expected(5, 5) += qb * t;
  EXPECT_EQ((c.full() - expected).cwiseAbs().maxCoeff(), 0.0);
  c.ee(0, 0) = 1.999;
  c.add_process_noise(t, g, q, 2.0, qb, 1.0);
  EXPECT_DOUBLE_EQ(c.ee(0, 0), 1.999 + q * t);
  EXPECT_DOUBLE_EQ(c.ee(1, 1), 0.5 + q * t);
}

// The dense Kalman update of P for H, R (Joseph form) and its gain.
Mat7 dense_update(const Mat7& p, const Eigen::MatrixXd& h, const Eigen::MatrixXd& r,
                  Eigen::MatrixXd* k) {
  const Eigen::MatrixXd s = h * p * h.transpose() + r;
  *k = p * h.transpose() * s.inverse();
  const Mat7 ikh = Mat7::Identity() - *k * h;
  return ikh * p * ikh.transpose() + *k * r * k->transpose();
}

TEST(AttitudeErrorCovariance, ConditioningIsTheDenseKalmanUpdate) {
  std::mt19937_64 rng(33);
  double worst_p = 0.0, worst_k = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    const Mat7 p = random_covariance(rng);
    const double noise = std::pow(10.0, -4.0 + 3.0 * (trial % 5) / 4.0);  // 1e-4 .. 0.18 (m/s)²
    {
      Eigen::MatrixXd h = Eigen::MatrixXd::Zero(2, 7), k;
      h.leftCols(2).setIdentity();
      const Mat7 expected = dense_update(p, h, noise * Eigen::MatrixXd::Identity(2, 2), &k);
      ErrorCovariance c = blocks_of(p);
      const ErrorCovariance::VelocityGain gain = c.condition_on_velocity(noise);
      worst_p = std::max(worst_p, scaled_difference(c.full(), expected));
      Eigen::Matrix<double, 7, 2> got;
      got << gain.v, gain.e, gain.b_t.transpose();
      worst_k = std::max(worst_k, (got - k).cwiseAbs().maxCoeff() / k.cwiseAbs().maxCoeff());
      const Eigen::Matrix2d s = p.topLeftCorner<2, 2>() + noise * Eigen::Matrix2d::Identity();
      worst_k = std::max(worst_k, (gain.s - s).cwiseAbs().maxCoeff() / s.norm());
      worst_k = std::max(worst_k, (gain.s_inv * s - Eigen::Matrix2d::Identity()).norm());
    }
    {
      const double rb = noise * 1e-5;  // (rad/s)²: against P_bb ~ 1e-6
      Eigen::MatrixXd h = Eigen::MatrixXd::Zero(3, 7), k;
      h.rightCols(3) = -Eigen::Matrix3d::Identity();
      const Mat7 expected = dense_update(p, h, rb * Eigen::MatrixXd::Identity(3, 3), &k);
      ErrorCovariance c = blocks_of(p);
      const Eigen::Matrix<double, 7, 3> gain = c.condition_on_bias(rb);
      worst_p = std::max(worst_p, scaled_difference(c.full(), expected));
      worst_k = std::max(worst_k, (gain - k).cwiseAbs().maxCoeff() / k.cwiseAbs().maxCoeff());
    }
  }
  std::printf("conditioning: P vs dense Joseph %.2e (scaled), gains %.2e (relative)\n", worst_p,
              worst_k);
  // P − K S Kᵀ against the Joseph form: algebraically equal for the optimal gain; the difference
  // is rounding amplified by the posterior's conditioning (≤ 1e3 here), ~1e-13 measured; 1e-10.
  EXPECT_LT(worst_p, 1e-10);
  EXPECT_LT(worst_k, 1e-12);
}

}  // namespace
}  // namespace fusegraph::attitude_test
