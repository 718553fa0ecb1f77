// Monte Carlo stability tests T1–T4 of ALGORITHM §7.3 on the F2 drift filter (DriftFilter), at a
// size that runs in CI in seconds. References: the seed's bound B = Q'/λ + R (§7.1), the
// Sinopoli sandwich S̄ = Q'/λ ≤ E[P] ≤ V̄ (MARE fixed point, §7.2), χ² consistency (T4).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdio>
#include <random>
#include <vector>

#include "drift_filter.hpp"

namespace fusegraph::hybrid {
namespace {

using Mat2 = Eigen::Matrix2d;
constexpr double kQd = 1e-6, kR = 1e-3, kFo = 1000.0;  // §7.3 grid constants (per step, T = 1)

enum class Switching { kIndependent, kSeed, kBursty };

struct McConfig {
  double lambda_d = 0.2;
  double lambda_f = 1.0;  // kIndependent only
  double burst = 50.0;    // kBursty: mean on-burst length, samples
  Switching switching = Switching::kIndependent;
  Mat2 r = kR * Mat2::Identity();
  double p0 = 0.0;  // P_0 = p0·I
  int runs = 300, steps = 2000;
  unsigned seed = 1;
};

struct McResult {
  Mat2 tail_mean = Mat2::Zero();   // mean over runs of the second-half average of P⁻
  Mat2 tail_se = Mat2::Zero();     // its standard error (runs are independent)
  std::vector<double> mean_trace;  // run-mean of trace P⁻ per step
  std::vector<double> trace_se;    // its standard error per step
  Mat2 early_tail = Mat2::Zero(), late_tail = Mat2::Zero();  // third and fourth quarter means
};

McResult monte_carlo(const McConfig& mc) {
  DriftFilterConfig c;  // steps of dt = 1 s: Q = q_d
  c.q_d = kQd;
  c.forgetting = Forgetting::kSeed;
  c.sigma_f = std::sqrt(kFo * kQd);  // Q_F = f_o·Q_d (the stability slide's form, §5.4)
  c.p0 = mc.p0;
  std::mt19937_64 rng(mc.seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  McResult out;
  out.mean_trace.assign(mc.steps, 0.0);
  std::vector<double> trace_sq(mc.steps, 0.0);
  Mat2 sum = Mat2::Zero(), sum_sq = Mat2::Zero();
  const int half = mc.steps / 2, quarter = 3 * mc.steps / 4;
  const DriftFilter::Matrix23 e12 = Eigen::Matrix<double, 2, 3>::Identity();
  for (int run = 0; run < mc.runs; ++run) {
    DriftFilter f2(c);
    bool qri_prev = u(rng) < mc.lambda_d;
    Mat2 tail = Mat2::Zero(), q3 = Mat2::Zero(), q4 = Mat2::Zero();
    for (int k = 0; k < mc.steps; ++k) {
      bool gamma_d = false, gamma_f = true;
      switch (mc.switching) {
        case Switching::kIndependent:
          gamma_d = u(rng) < mc.lambda_d;
          gamma_f = u(rng) < mc.lambda_f;
          break;
        case Switching::kSeed:  // γ_f = 0 exactly on QRI 0→1, QRI i.i.d.
          gamma_d = u(rng) < mc.lambda_d;
          gamma_f = !(gamma_d && !qri_prev);
          break;
        case Switching::kBursty: {  // two-state Markov QRI with mean λ, mean burst `burst`
          const double p10 = 1.0 / mc.burst, p01 = mc.lambda_d * p10 / (1.0 - mc.lambda_d);
          gamma_d = qri_prev ? u(rng) >= p10 : u(rng) < p01;
          gamma_f = !(gamma_d && !qri_prev);
          break;
        }
      }
      qri_prev = gamma_d;
      f2.predict(gamma_f, gamma_d, 1.0);
      const Mat2 p = f2.covariance().topLeftCorner<2, 2>();
      out.mean_trace[k] += p.trace() / mc.runs;
      trace_sq[k] += p.trace() * p.trace();
      if (k >= half) tail += p / (mc.steps - half);
      if (k >= half && k < quarter) q3 += p / (quarter - half);
      if (k >= quarter) q4 += p / (mc.steps - quarter);
      if (gamma_d) f2.update(Eigen::Vector2d::Zero(), mc.r, e12);
    }
    sum += tail;
    sum_sq += tail.cwiseProduct(tail);
    out.early_tail += q3 / mc.runs;
    out.late_tail += q4 / mc.runs;
  }
  out.tail_mean = sum / mc.runs;
  out.trace_se.resize(mc.steps);
  for (int k = 0; k < mc.steps; ++k) {
    const double m = out.mean_trace[k];
    const double var = std::max(0.0, (trace_sq[k] - mc.runs * m * m) / (mc.runs - 1));
    out.trace_se[k] = std::sqrt(var / mc.runs);
  }
  const Mat2 var = (sum_sq - sum.cwiseProduct(sum) / mc.runs) / (mc.runs - 1);
  out.tail_se = (var / mc.runs).cwiseMax(0.0).cwiseSqrt();
  return out;
}

double q_prime(double lambda_f) { return kQd + (1.0 - lambda_f) * kFo * kQd; }

// V̄ = g_λ(V̄): V = V + Q' − λ V (V + R)⁻¹ V, by fixed-point iteration (§7.2).
Mat2 mare_fixed_point(double lambda, double qp, const Mat2& r) {
  Mat2 v = qp / lambda * Mat2::Identity() + r;
  for (int i = 0; i < 200000; ++i) {
    Mat2 next = v + qp * Mat2::Identity() - lambda * v * (v + r).inverse() * v;
    if ((next - v).cwiseAbs().maxCoeff() < 1e-16) return next;
    v = next;
  }
  return v;
}

// Smallest eigenvalue of the symmetric part of a 2×2 matrix (closed form).
double min_eig(const Mat2& m) {
  const double a = m(0, 0), d = m(1, 1), b = 0.5 * (m(0, 1) + m(1, 0));
  return 0.5 * (a + d) - std::sqrt(0.25 * (a - d) * (a - d) + b * b);
}

const Mat2 kMatrixR = (Mat2() << 1e-3, 4e-4, 4e-4, 6e-4).finished();  // non-diagonal R_d

TEST(Stability, T1MeanCovarianceBoundsIndependentSwitches) {
  int checked = 0;
  for (const Mat2& r : {Mat2(kR * Mat2::Identity()), kMatrixR}) {
    for (double lambda : {0.02, 0.05, 0.1, 0.2, 0.5, 0.9, 1.0}) {
      for (double lambda_f : {1.0, 0.99}) {
        const double qp = q_prime(lambda_f);
        const Mat2 bound = qp / lambda * Mat2::Identity() + r;  // B (seed, §7.1)
        const Mat2 lower = qp / lambda * Mat2::Identity();      // S̄
        const Mat2 upper = mare_fixed_point(lambda, qp, r);     // V̄
        McConfig mc;
        mc.lambda_d = lambda;
        mc.lambda_f = lambda_f;
        mc.r = r;
        mc.seed = 100 + checked;
        const McResult zero = monte_carlo(mc);
        mc.p0 = 1e4 * bound(0, 0);
        const McResult big = monte_carlo(mc);
        const double se = 3.0 * zero.tail_se.maxCoeff();
        // (a) tail < B (Loewner, within 3 SE).
        EXPECT_GT(min_eig(bound - zero.tail_mean), -se) << "λ=" << lambda << " λf=" << lambda_f;
        EXPECT_GT(min_eig(bound - big.tail_mean), -se);
        // (b) S̄ ≤ tail ≤ V̄ within 3 SE.
        EXPECT_GT(min_eig(zero.tail_mean - lower), -se) << "λ=" << lambda << " λf=" << lambda_f;
        EXPECT_GT(min_eig(upper - zero.tail_mean), -se) << "λ=" << lambda << " λf=" << lambda_f;
        // (c) from P_0 > B: the Jensen recursion m ← m − λ m (m + R)⁻¹ m + Q' decreases
        // monotonically until below B, the Monte Carlo mean stays under it and falls below B.
        Mat2 m = (mc.p0 + qp) * Mat2::Identity();  // E[P⁻_0] (the first prediction)
        double prev = m.trace();
        bool below = false;
        for (std::size_t k = 0; k < big.mean_trace.size() && !below; ++k) {
          EXPECT_LE(big.mean_trace[k], m.trace() * (1.0 + 1e-9) + 3.0 * big.trace_se[k])
              << "k=" << k;
          m = m - lambda * m * (m + r).inverse() * m + qp * Mat2::Identity();
          EXPECT_LT(m.trace(), prev);
          prev = m.trace();
          below = min_eig(bound - m) > 0.0;
        }
        EXPECT_TRUE(below);
        EXPECT_LT(big.tail_mean.trace(), bound.trace());
        // (d) same tail from both initial conditions.
        const Mat2 diff = (zero.tail_mean - big.tail_mean).cwiseAbs();
        const Mat2 se_diff =
            (zero.tail_se.cwiseProduct(zero.tail_se) + big.tail_se.cwiseProduct(big.tail_se))
                .cwiseSqrt();
        EXPECT_TRUE(((diff - 3.0 * se_diff).array() <= 1e-15).all()) << "λ=" << lambda;
        if (lambda == 0.2 && lambda_f == 0.99 && r == Mat2(kR * Mat2::Identity())) {
          std::printf("T1 λ=0.2 λf=0.99: tail %.3e S̄ %.3e V̄ %.3e B %.3e\n", zero.tail_mean(0, 0),
                      lower(0, 0), upper(0, 0), bound(0, 0));
          EXPECT_NEAR(zero.tail_mean(0, 0), 1.92e-4, 0.15e-4) << "§7.3 prototype figure";
        }
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 28);
}

TEST(Stability, T2SeedSwitchingForgettingOnQriRise) {
  for (double lambda : {0.05, 0.2, 0.5, 0.9}) {
    const double lambda_f = 1.0 - lambda * (1.0 - lambda);  // P(QRI 0→1) for i.i.d. QRI
    const double qp = q_prime(lambda_f);
    const Mat2 bound = qp / lambda * Mat2::Identity() + kR * Mat2::Identity();
    McConfig mc;
    mc.switching = Switching::kSeed;
    mc.lambda_d = lambda;
    const McResult zero = monte_carlo(mc);
    mc.p0 = 1e4 * bound(0, 0);
    mc.seed = 2;
    const McResult big = monte_carlo(mc);
    const double se = 3.0 * std::max(zero.tail_se.maxCoeff(), big.tail_se.maxCoeff());
    EXPECT_GT(min_eig(bound - zero.tail_mean), -se) << "(a) λ=" << lambda;
    EXPECT_GT(min_eig(bound - big.tail_mean), -se) << "(a) λ=" << lambda;
    EXPECT_LT(std::abs(zero.tail_mean(0, 0) - big.tail_mean(0, 0)),
              3.0 * std::hypot(zero.tail_se(0, 0), big.tail_se(0, 0)))
        << "(d) λ=" << lambda;
  }
}

TEST(Stability, T3BurstyQriIsBoundedButCanExceedTheSeedBound) {
  for (double burst : {10.0, 50.0, 100.0}) {
    const double lambda = 0.05;
    const double lambda_f = 1.0 - lambda / burst;  // one 0→1 rise per burst
    const double bound = q_prime(lambda_f) / lambda + kR;
    McConfig mc;
    mc.switching = Switching::kBursty;
    mc.lambda_d = lambda;
    mc.burst = burst;
    mc.steps = 6000;
    mc.runs = 200;
    const McResult res = monte_carlo(mc);
    ASSERT_TRUE(res.tail_mean.allFinite());
    // Stationary: third- and fourth-quarter means agree (within 15 %, several SE at this size).
    EXPECT_NEAR(res.early_tail(0, 0) / res.late_tail(0, 0), 1.0, 0.15) << "burst " << burst;
    std::printf(
        "T3 bursty QRI (λ=0.05, mean burst %.0f): tail/B = %.2f (documented limitation: "
        "can exceed 1)\n",
        burst, res.tail_mean(0, 0) / bound);
  }
}

TEST(Stability, T4FilterConsistencyOnModelData) {
  // Truth: random-walk drift with q_d, plus a jump N(0, σ_f² I) whenever γ_f = 0 (so the
  // forgetting term is part of the true model); y = x + v. NEES averaged over runs ≈ 2.
  const int runs = 400, steps = 1500;
  const double lambda = 0.3, lambda_f = 0.98;
  const Mat2 r = kMatrixR;
  Mat2 r_l = Mat2::Zero();  // Cholesky factor of R, 2×2 closed form
  r_l(0, 0) = std::sqrt(r(0, 0));
  r_l(1, 0) = r(1, 0) / r_l(0, 0);
  r_l(1, 1) = std::sqrt(r(1, 1) - r_l(1, 0) * r_l(1, 0));
  DriftFilterConfig c;  // steps of dt = 1 s: Q = q_d
  c.q_d = kQd;
  c.sigma_f = 0.01;
  c.p0 = 1e-4;
  std::mt19937_64 rng(77);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::vector<int> probes = {300, 800, 1499};
  std::vector<double> nees(probes.size(), 0.0);
  double sq_err = 0.0, trace_p = 0.0;
  const DriftFilter::Matrix23 e12 = Eigen::Matrix<double, 2, 3>::Identity();
  for (int run = 0; run < runs; ++run) {
    DriftFilter f2(c);
    Eigen::Vector2d x(std::sqrt(c.p0) * n01(rng), std::sqrt(c.p0) * n01(rng));
    for (int k = 0; k < steps; ++k) {
      const bool gamma_f = u(rng) < lambda_f, gamma_d = u(rng) < lambda;
      x += std::sqrt(kQd) * Eigen::Vector2d(n01(rng), n01(rng));
      if (!gamma_f) x += c.sigma_f * Eigen::Vector2d(n01(rng), n01(rng));
      f2.predict(gamma_f, true, 1.0);
      if (gamma_d) {
        const Eigen::Vector2d y = x + r_l * Eigen::Vector2d(n01(rng), n01(rng));
        f2.update(y, r, e12);
      }
      const Eigen::Vector2d err = x - f2.state().head<2>();
      const Mat2 p = f2.covariance().topLeftCorner<2, 2>();
      for (std::size_t i = 0; i < probes.size(); ++i) {
        if (k == probes[i]) nees[i] += err.dot(p.inverse() * err) / runs;
      }
      if (k >= steps / 2) {
        sq_err += err.squaredNorm();
        trace_p += p.trace();
      }
    }
  }
  // 99.9 % band of the mean of `runs` χ²₂ values: 2 ± 3.29·sqrt(4/runs) (normal approximation).
  const double half_band = 3.29 * std::sqrt(4.0 / runs);
  for (std::size_t i = 0; i < probes.size(); ++i) {
    EXPECT_NEAR(nees[i], 2.0, half_band) << "NEES at k=" << probes[i];
  }
  std::printf("T4: mean NEES %.3f %.3f %.3f; MSE / trace(P) = %.3f\n", nees[0], nees[1], nees[2],
              sq_err / trace_p);
  EXPECT_NEAR(sq_err / trace_p, 1.0, 0.1);
}

}  // namespace
}  // namespace fusegraph::hybrid
