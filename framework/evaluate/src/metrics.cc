#include "fusegraph/eval/metrics.hpp"

#include <algorithm>
#include <stdexcept>

#include "fusegraph/math/rotation.hpp"

namespace fusegraph::eval {

BroadError broad_error(const Eigen::Quaterniond& q_est, const Eigen::Quaterniond& q_true) {
  // q_err = q_est ⊗ q_true* : the error expressed in the world frame (data/README.md).
  const Eigen::Quaterniond e = q_est.normalized() * q_true.normalized().conjugate();
  const double w = std::abs(e.w()), x = e.x(), y = e.y(), z = std::abs(e.z());
  // For a unit q_err these equal the README's 2·acos(√(w² + z²)), 2·atan(|z/w|), 2·acos(|w|);
  // the atan2 forms keep full precision near zero error, where acos(1 − ε) loses half the digits.
  BroadError out;
  out.inclination = 2.0 * std::atan2(std::sqrt(x * x + y * y), std::sqrt(w * w + z * z));
  out.heading = 2.0 * std::atan2(z, w);  // defined at w = 0
  out.total = 2.0 * std::atan2(e.vec().norm(), w);
  return out;
}

void OrientationErrors::add(const Eigen::Quaterniond& q_est, const Eigen::Quaterniond& q_true) {
  const BroadError b = broad_error(q_est, q_true);
  inclination.add(b.inclination);
  heading.add(b.heading);
  total.add(b.total);
  const Eigen::Vector3d e = rotation::quaternion_to_euler(q_est.normalized());
  const Eigen::Vector3d t = rotation::quaternion_to_euler(q_true.normalized());
  roll.add(rotation::wrap_angle(e(0) - t(0)));
  pitch.add(rotation::wrap_angle(e(1) - t(1)));
  yaw.add(rotation::wrap_angle(e(2) - t(2)));
}

namespace {

/// Regularised lower incomplete gamma P(a, x): series for x < a + 1, else the continued fraction
/// of Q = 1 − P (modified Lentz).
double gamma_p(double a, double x) {
  if (x <= 0.0) return 0.0;
  const double log_prefactor = -x + a * std::log(x) - std::lgamma(a);
  if (x < a + 1.0) {
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < 1000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < std::abs(sum) * 1e-16) break;
    }
    return sum * std::exp(log_prefactor);
  }
  const double tiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 1000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < 1e-16) break;
  }
  return 1.0 - std::exp(log_prefactor) * h;
}

}  // namespace

double chi2_cdf(double x, int dof) {
  if (dof < 1) throw std::invalid_argument("chi2_cdf: dof must be >= 1");
  return gamma_p(0.5 * dof, 0.5 * x);
}

double chi2_quantile(double p, int dof) {
  if (!(p > 0.0 && p < 1.0)) throw std::invalid_argument("chi2_quantile: p must be in (0, 1)");
  double lo = 0.0, hi = std::max(1.0, static_cast<double>(dof));
  while (chi2_cdf(hi, dof) < p) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (chi2_cdf(mid, dof) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

NisStatistics::NisStatistics(int dof, double confidence)
    : dof_(dof),
      lower_(chi2_quantile(0.5 * (1.0 - confidence), dof)),
      upper_(chi2_quantile(0.5 * (1.0 + confidence), dof)) {}

}  // namespace fusegraph::eval
