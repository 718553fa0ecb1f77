// Standard deviations of the fitted parameters (README "Standard deviations", ALGORITHM §3.3,
// §3.4 [E]) and the F distribution of the model selection (README "Model selection").
#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "calibration_internal.hpp"

namespace fusegraph::calib {
namespace {

// Continued fraction of the incomplete beta function (modified Lentz).
double beta_fraction(double a, double b, double x) {
  constexpr double kTiny = 1e-300, kEps = 1e-15;
  const double qab = a + b, qap = a + 1.0, qam = a - 1.0;
  double c = 1.0, d = 1.0 - qab * x / qap;
  if (std::fabs(d) < kTiny) d = kTiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m <= 500; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
    d = 1.0 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    h *= d * c;
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
    d = 1.0 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double step = d * c;
    h *= step;
    if (std::fabs(step - 1.0) < kEps) break;
  }
  return h;
}

// Regularized incomplete beta I_x(a, b).
double incomplete_beta(double a, double b, double x) {
  if (!(x > 0.0)) return 0.0;
  if (!(x < 1.0)) return 1.0;
  const double front = std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) +
                                a * std::log(x) + b * std::log1p(-x));
  if (x < (a + 1.0) / (a + b + 2.0)) return front * beta_fraction(a, b, x) / a;
  return 1.0 - front * beta_fraction(b, a, 1.0 - x) / b;
}

}  // namespace

double f_distribution_survival(double f, double d1, double d2) {
  if (!(d1 > 0.0) || !(d2 > 0.0) || std::isnan(f)) return std::nan("");
  if (!(f > 0.0)) return 1.0;
  if (std::isinf(f)) return 0.0;
  return incomplete_beta(0.5 * d2, 0.5 * d1, d2 / (d2 + d1 * f));
}

double f_distribution_critical(double alpha, double d1, double d2) {
  if (!(alpha > 0.0 && alpha < 1.0) || !(d1 > 0.0) || !(d2 > 0.0)) return std::nan("");
  double lo = 0.0, hi = 1.0;
  while (f_distribution_survival(hi, d1, d2) > alpha && hi < 1e12) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f_distribution_survival(mid, d1, d2) > alpha ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double condition_number(const Eigen::MatrixXd& symmetric) {
  if (symmetric.size() == 0) return 0.0;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(symmetric, Eigen::EigenvaluesOnly);
  const double lo = eig.eigenvalues().minCoeff(), hi = eig.eigenvalues().maxCoeff();
  if (!(lo > 0.0)) return std::numeric_limits<double>::infinity();
  return hi / lo;
}

Uncertainty estimate_uncertainty(ceres::Problem& problem, const std::vector<BlockColumns>& blocks,
                                 double equations, const std::vector<double>& prior_variance) {
  ceres::Problem::EvaluateOptions eo;
  for (const BlockColumns& b : blocks) eo.parameter_blocks.push_back(b.block);
  eo.num_threads = 1;
  eo.apply_loss_function = false;
  double plain = 0.0;
  problem.Evaluate(eo, &plain, nullptr, nullptr, nullptr);
  eo.apply_loss_function = true;
  double robust = 0.0;
  ceres::CRSMatrix crs;
  problem.Evaluate(eo, &robust, nullptr, nullptr, &crs);
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r) {
    for (int i = crs.rows[static_cast<std::size_t>(r)];
         i < crs.rows[static_cast<std::size_t>(r) + 1]; ++i) {
      j(r, crs.cols[static_cast<std::size_t>(i)]) = crs.values[static_cast<std::size_t>(i)];
    }
  }
  const long p = crs.num_cols;
  Uncertainty u;
  u.stats.rss = 2.0 * plain;
  u.stats.equations = equations;
  u.stats.parameters = static_cast<double>(p);
  const double dof = equations - static_cast<double>(p);
  if (dof > 2.0) {
    u.stats.variance_factor = 2.0 * robust / dof;
    u.stats.t_factor = std::sqrt(dof / (dof - 2.0));
  }
  // Jacobi scaling, then the pseudo-inverse of the scaled JᵀJ.
  const Eigen::MatrixXd h = j.transpose() * j;
  Eigen::VectorXd scale(p);
  for (long c = 0; c < p; ++c) scale[c] = h(c, c) > 0.0 ? 1.0 / std::sqrt(h(c, c)) : 0.0;
  const Eigen::MatrixXd hs = scale.asDiagonal() * h * scale.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(hs);
  const double top = p > 0 ? eig.eigenvalues().maxCoeff() : 0.0;
  Eigen::MatrixXd pinv = Eigen::MatrixXd::Zero(p, p);
  std::vector<bool> column_ok(static_cast<std::size_t>(p), true);
  for (long e = 0; e < p; ++e) {
    const double lambda = eig.eigenvalues()[e];
    const Eigen::VectorXd v = eig.eigenvectors().col(e);
    if (lambda > 1e-12 * top && top > 0.0) {
      pinv += v * v.transpose() / lambda;
    } else {  // a direction the data does not see: the parameters in it are not determined
      for (long c = 0; c < p; ++c)
        if (std::fabs(v[c]) > 0.1) column_ok[static_cast<std::size_t>(c)] = false;
    }
  }
  for (long c = 0; c < p; ++c)
    if (scale[c] == 0.0) column_ok[static_cast<std::size_t>(c)] = false;
  // With ν ≤ 2 the residuals cannot estimate the scale: the measured noise alone (the floor
  // below) when it is known, else the residuals' a-priori σ (s² = 1).
  const bool have_prior = static_cast<long>(prior_variance.size()) == j.rows();
  u.stats.scale_from_residuals = dof > 2.0;
  const double factor = u.stats.scale_from_residuals || !have_prior
                            ? u.stats.t_factor * u.stats.t_factor * u.stats.variance_factor
                            : 0.0;
  const Eigen::MatrixXd h_inv = scale.asDiagonal() * pinv * scale.asDiagonal();
  u.covariance = factor * h_inv;
  Eigen::VectorXd floor = Eigen::VectorXd::Zero(p);  // the measured noise, propagated
  if (have_prior) {
    const Eigen::Map<const Eigen::VectorXd> v(prior_variance.data(), j.rows());
    floor = (h_inv * (j.transpose() * v.asDiagonal() * j) * h_inv).diagonal();
  }
  long column = 0;
  for (const BlockColumns& b : blocks) {
    const int size = problem.ParameterBlockSize(b.block);
    std::vector<double> sd(static_cast<std::size_t>(size), 0.0);
    std::vector<bool> ok(static_cast<std::size_t>(size), true);
    for (const int index : b.index) {
      const auto i = static_cast<std::size_t>(index);
      ok[i] = column_ok[static_cast<std::size_t>(column)];
      sd[i] = ok[i] ? std::sqrt(std::max({0.0, u.covariance(column, column), floor[column]})) : 0.0;
      ++column;
    }
    u.stddev.push_back(std::move(sd));
    u.determined.push_back(std::move(ok));
  }
  return u;
}

}  // namespace fusegraph::calib
