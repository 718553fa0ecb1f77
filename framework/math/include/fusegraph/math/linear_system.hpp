// Exact discretisation of a continuous-time linear system (seed "state-space modelling" slides;
// used by the kalman_filter plugin, ALGORITHM §4.1).
//
// Continuous model: ẋ = A x + B u + w,  E[w(t) w(s)ᵀ] = Q_c δ(t − s); u held constant over each
// sample of length T (zero-order hold). Then
//   x_{k+1} = Φ x_k + Γ u_k + w_k ,   Φ = e^{A T},  Γ = ∫₀ᵀ e^{A s} ds · B ,
//   Q_d = E[w_k w_kᵀ] = ∫₀ᵀ e^{A s} Q_c e^{Aᵀ s} ds.
// Φ and Γ come from one matrix exponential of the augmented matrix
//   exp( [A B; 0 0] T ) = [Φ Γ; 0 I].
// Q_d comes from Van Loan's method (C. F. Van Loan, IEEE TAC 23(3), 1978):
//   exp( [−A Q_c; 0 Aᵀ] T ) = [· G12; 0 G22],  Φ = G22ᵀ,  Q_d = G22ᵀ G12 = Φ G12 (symmetrised).
//
// These run at configuration time: dynamic sizes, allocation allowed. Bad shapes or a sample
// time that is not finite and > 0 throw std::invalid_argument (callers turn it into a
// ConfigError naming the key).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <stdexcept>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>

namespace fusegraph::linear_system {

/// Discrete transition and input matrices.
struct DiscreteModel {
  Eigen::MatrixXd phi;    // n×n
  Eigen::MatrixXd gamma;  // n×m (n×0 when there is no input)
};

/// e^{M}, by Eigen's scaling-and-squaring Padé approximant.
inline Eigen::MatrixXd matrix_exponential(const Eigen::MatrixXd& m) {
  if (m.rows() != m.cols())
    throw std::invalid_argument("matrix exponential of a non-square matrix");
  return m.exp();
}

namespace detail {
inline void check_sample_time(double t) {
  if (!std::isfinite(t) || !(t > 0.0))
    throw std::invalid_argument("sample time must be finite and > 0");
}
inline void check_square(const Eigen::MatrixXd& a, const char* name) {
  if (a.rows() != a.cols() || a.rows() == 0)
    throw std::invalid_argument(std::string(name) + " must be square and non-empty, got " +
                                std::to_string(a.rows()) + "x" + std::to_string(a.cols()));
  if (!a.allFinite()) throw std::invalid_argument(std::string(name) + " has non-finite entries");
}
}  // namespace detail

/// Φ = e^{AT}, Γ = ∫₀ᵀ e^{As} ds B, via exp([A B; 0 0]·T). B may have zero columns.
inline DiscreteModel discretize(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double t) {
  detail::check_square(a, "A");
  detail::check_sample_time(t);
  const Eigen::Index n = a.rows();
  const Eigen::Index m = b.cols();
  if (m > 0 && b.rows() != n)
    throw std::invalid_argument("B must have as many rows as A (" + std::to_string(n) + "), got " +
                                std::to_string(b.rows()));
  if (!b.allFinite()) throw std::invalid_argument("B has non-finite entries");
  Eigen::MatrixXd aug = Eigen::MatrixXd::Zero(n + m, n + m);
  aug.topLeftCorner(n, n) = a * t;
  if (m > 0) aug.topRightCorner(n, m) = b * t;
  const Eigen::MatrixXd e = matrix_exponential(aug);
  return {e.topLeftCorner(n, n), e.topRightCorner(n, m)};
}

/// Q_d = ∫₀ᵀ e^{As} Q_c e^{Aᵀs} ds by Van Loan's method. Q_c must be n×n (symmetric, PSD for a
/// meaningful result; the output is symmetrised).
inline Eigen::MatrixXd van_loan_process_noise(const Eigen::MatrixXd& a, const Eigen::MatrixXd& qc,
                                              double t) {
  detail::check_square(a, "A");
  detail::check_square(qc, "Q_c");
  detail::check_sample_time(t);
  const Eigen::Index n = a.rows();
  if (qc.rows() != n) throw std::invalid_argument("Q_c must have the size of A");
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  m.topLeftCorner(n, n) = -a * t;
  m.topRightCorner(n, n) = qc * t;
  m.bottomRightCorner(n, n) = a.transpose() * t;
  const Eigen::MatrixXd g = matrix_exponential(m);
  const Eigen::MatrixXd phi = g.bottomRightCorner(n, n).transpose();
  Eigen::MatrixXd qd = phi * g.topRightCorner(n, n);
  Eigen::MatrixXd sym = 0.5 * (qd + qd.transpose());
  return sym;
}

}  // namespace fusegraph::linear_system
