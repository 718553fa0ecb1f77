// Exact discretisation of ẋ = A x + B u + w (E[w wᵀ] = Q_c δ) for any step dt, without
// allocation after construction: the per-step form of framework/include/fusegraph/
// linear_system.hpp (which allocates and runs at configuration time), for the kalman_filter
// node's `form: continuous`, whose dt comes from the stamps.
//
//   Φ = e^{A dt},  Γ = ∫₀^dt e^{As} ds B         from exp([A B; 0 0]·dt) = [Φ Γ; 0 I]
//   Q_d = ∫₀^dt e^{As} Q_c e^{Aᵀs} ds              Van Loan: exp([−A Q_c; 0 Aᵀ]·dt) = [· G12; 0
//   G22],
//                                                  Q_d = G22ᵀ G12 (symmetrised)
// The matrix exponential is scaling and squaring with a Taylor polynomial: M/2^s with
// ‖M/2^s‖₁ ≤ 1/2, 18 terms (truncation < 0.5¹⁹/19! ≈ 2e-23 relative), then s squarings. Tested
// against Eigen's Padé exponential (linear_system.hpp) in kalman_continuous_test.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace fusegraph::kalman_filter {

class ContinuousDiscretizer {
 public:
  ContinuousDiscretizer() = default;
  /// A (n×n), B (n×p, p may be 0), Q_c (n×n, or 0×0 for none). Allocates the work buffers.
  ContinuousDiscretizer(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                        const Eigen::MatrixXd& qc)
      : a_(a), b_(b), qc_(qc) {
    const Eigen::Index n = a.rows(), p = b.cols();
    const Eigen::Index m = std::max(n + p, qc.size() > 0 ? 2 * n : Eigen::Index{0});
    for (Eigen::MatrixXd* w : {&m_, &e_, &term_, &tmp_}) w->resize(m, m);
    phi_.resize(n, n);
    gamma_.resize(n, p);
    qd_.resize(n, n);
  }

  /// Computes Φ, Γ (and Q_d when Q_c was given) for the step dt > 0. No allocation.
  void discretize(double dt) {
    const Eigen::Index n = a_.rows(), p = b_.cols();
    // [A B; 0 0]·dt
    auto m = m_.topLeftCorner(n + p, n + p);
    m.setZero();
    m.topLeftCorner(n, n) = a_ * dt;
    if (p > 0) m.topRightCorner(n, p) = b_ * dt;
    exponential(n + p);
    phi_ = e_.topLeftCorner(n, n);
    if (p > 0) gamma_ = e_.topLeftCorner(n + p, n + p).topRightCorner(n, p);
    if (qc_.size() > 0) {  // Van Loan
      auto v = m_.topLeftCorner(2 * n, 2 * n);
      v.setZero();
      v.topLeftCorner(n, n) = -a_ * dt;
      v.topRightCorner(n, n) = qc_ * dt;
      v.bottomRightCorner(n, n) = a_.transpose() * dt;
      exponential(2 * n);
      const auto g = e_.topLeftCorner(2 * n, 2 * n);
      qd_.noalias() = g.bottomRightCorner(n, n).transpose() * g.topRightCorner(n, n);
      tmp_.topLeftCorner(n, n) = qd_.transpose();
      qd_ = 0.5 * (qd_ + tmp_.topLeftCorner(n, n));
    }
  }

  const Eigen::MatrixXd& phi() const { return phi_; }
  const Eigen::MatrixXd& gamma() const { return gamma_; }
  /// Q_d of the last discretize() (only when Q_c was given).
  const Eigen::MatrixXd& process_noise() const { return qd_; }

 private:
  // e_ (top-left k×k) = exp(m_ top-left k×k).
  void exponential(Eigen::Index k) {
    auto m = m_.topLeftCorner(k, k);
    auto e = e_.topLeftCorner(k, k);
    auto term = term_.topLeftCorner(k, k);
    auto tmp = tmp_.topLeftCorner(k, k);
    const double norm = m.cwiseAbs().colwise().sum().maxCoeff();
    int squarings = 0;
    if (norm > 0.5) squarings = static_cast<int>(std::ceil(std::log2(norm / 0.5)));
    squarings = std::clamp(squarings, 0, 60);
    m *= std::ldexp(1.0, -squarings);
    e.setIdentity();
    term.setIdentity();
    for (int j = 1; j <= kTerms; ++j) {  // Σ M^j / j!
      tmp.noalias() = term * m;
      term = tmp / static_cast<double>(j);
      e += term;
    }
    for (int s = 0; s < squarings; ++s) {
      tmp.noalias() = e * e;
      e = tmp;
    }
  }

  static constexpr int kTerms = 18;
  Eigen::MatrixXd a_, b_, qc_;
  Eigen::MatrixXd m_, e_, term_, tmp_;  // work, max(n + p, 2n) square
  Eigen::MatrixXd phi_, gamma_, qd_;
};

}  // namespace fusegraph::kalman_filter
