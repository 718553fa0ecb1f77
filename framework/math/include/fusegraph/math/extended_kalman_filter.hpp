// Extended Kalman filter with Jacobians by automatic differentiation (seed EKF slides,
// ALGORITHM §4.1, §6.3).
//
// A model is written once, as templates on the scalar type, and the filter differentiates it
// with ceres::Jet (forward-mode automatic differentiation; exact to round-off):
//
//   struct MyModel {
//     static constexpr int kStates = 6, kInputs = 3, kMeasurements = 2;
//     template <typename T>   // x_{k+1} = f(x_k, u_k)
//     Eigen::Matrix<T, kStates, 1> f(const Eigen::Matrix<T, kStates, 1>& x,
//                                    const Eigen::Matrix<T, kInputs, 1>& u) const;
//     template <typename T>   // y_k = h(x_k)
//     Eigen::Matrix<T, kMeasurements, 1> h(const Eigen::Matrix<T, kStates, 1>& x) const;
//     // Optional hooks (detected at compile time):
//     //   MeasVector residual(const MeasVector& y, const MeasVector& hx) const;  // e.g. wrap
//     angles
//     //   void normalize(StateVector& x) const;                                   // e.g. wrap yaw
//   };
//
// Propagation (seed slide "ciclo de propagación"):
//   x⁻ = f(x̂, u) ;  F_x = ∂f/∂x, F_u = ∂f/∂u at (x̂, u) ;  Q_k = F_u U F_uᵀ + Q'
//   P⁻ = F_x P F_xᵀ + Q_k                 (U = covariance of the input u, Q' = additive noise)
// Update (seed slide "ciclo de actualización", with H_v = I; ALGORITHM §10.9):
//   e = y − h(x⁻) (or residual(y, h(x⁻))) ;  H_x = ∂h/∂x at x⁻ ;  then the Joseph-form update of
//   kalman.hpp (LDLT solve, symmetrised P, NIS), optionally row-switched (ALGORITHM §6.2).
//
// Invariants: P symmetric; an update whose S is not SPD or whose numbers are not finite is
// refused (state left at the prediction, `last_update_ok()` false). A prediction that would make
// the state non-finite is refused too (state and P kept; `last_predict_ok()` false).
// Fixed sizes; no heap allocation. This header pulls in <ceres/jet.h> (header-only); it is
// opt-in and not included by node.hpp.
#pragma once

#include <ceres/jet.h>

#include <Eigen/Core>
#include <type_traits>
#include <utility>

#include "fusegraph/math/kalman.hpp"

namespace fusegraph {

template <class Model>
class ExtendedKalmanFilter {
 public:
  static constexpr int N = Model::kStates;
  static constexpr int U = Model::kInputs;
  static constexpr int M = Model::kMeasurements;
  using StateVector = Eigen::Matrix<double, N, 1>;
  using StateMatrix = Eigen::Matrix<double, N, N>;
  using InputVector = Eigen::Matrix<double, U, 1>;
  using InputMatrix = Eigen::Matrix<double, U, U>;
  using InputJacobian = Eigen::Matrix<double, N, U>;
  using MeasVector = Eigen::Matrix<double, M, 1>;
  using MeasMatrix = Eigen::Matrix<double, M, M>;
  using MeasJacobian = Eigen::Matrix<double, M, N>;
  using RowMask = typename kalman::KalmanWorkspace<N, M>::RowMask;
  static constexpr RowMask kAllRows = (RowMask{1} << M) - 1;

  explicit ExtendedKalmanFilter(Model model = Model()) : model_(std::move(model)) {
    x_.setZero();
    p_.setIdentity();
    fx_.setIdentity();
    fu_.setZero();
    hx_.setZero();
  }

  Model& model() { return model_; }
  const Model& model() const { return model_; }

  void reset(const StateVector& x0, const StateMatrix& p0) {
    x_ = x0;
    p_ = p0;
    kalman::symmetrize(p_);
  }

  /// f(x, u) and its Jacobians F_x (N×N), F_u (N×U), by one forward-mode Jet pass.
  static void propagate_with_jacobians(const Model& model, const StateVector& x,
                                       const InputVector& u, StateVector& fx_value,
                                       StateMatrix& f_x, InputJacobian& f_u) {
    using Jet = ceres::Jet<double, N + U>;
    Eigen::Matrix<Jet, N, 1> xj;
    Eigen::Matrix<Jet, U, 1> uj;
    for (int i = 0; i < N; ++i) xj[i] = Jet(x[i], i);
    for (int i = 0; i < U; ++i) uj[i] = Jet(u[i], N + i);
    const Eigen::Matrix<Jet, N, 1> out = model.template f<Jet>(xj, uj);
    for (int i = 0; i < N; ++i) {
      fx_value[i] = out[i].a;
      f_x.row(i) = out[i].v.template head<N>().transpose();
      f_u.row(i) = out[i].v.template tail<U>().transpose();
    }
  }

  /// h(x) and its Jacobian H_x (M×N), by one forward-mode Jet pass.
  static void measure_with_jacobian(const Model& model, const StateVector& x, MeasVector& hx_value,
                                    MeasJacobian& h_x) {
    using Jet = ceres::Jet<double, N>;
    Eigen::Matrix<Jet, N, 1> xj;
    for (int i = 0; i < N; ++i) xj[i] = Jet(x[i], i);
    const Eigen::Matrix<Jet, M, 1> out = model.template h<Jet>(xj);
    for (int i = 0; i < M; ++i) {
      hx_value[i] = out[i].a;
      h_x.row(i) = out[i].v.transpose();
    }
  }

  /// x⁻ = f(x̂, u); P⁻ = F_x P F_xᵀ + F_u U F_uᵀ + Q' (seed EKF slide, ALGORITHM §6.3).
  /// Returns false (state and P unchanged) if the prediction is not finite.
  bool predict(const InputVector& u, const InputMatrix& input_covariance,
               const StateMatrix& additive_noise) {
    StateVector next;
    propagate_with_jacobians(model_, x_, u, next, fx_, fu_);
    if constexpr (requires(const Model& m, StateVector& s) { m.normalize(s); }) {
      model_.normalize(next);
    }
    q_.noalias() = fu_ * input_covariance * fu_.transpose();
    q_ += additive_noise;
    if (!next.allFinite() || !fx_.allFinite() || !q_.allFinite()) {
      predict_ok_ = false;
      return false;
    }
    x_ = next;
    workspace_.predict_covariance(p_, fx_, q_);
    predict_ok_ = true;
    return true;
  }

  /// Update with measurement y and covariance R, using the rows in `mask` (all by default).
  /// Returns false when refused (see the invariants above).
  bool update(const MeasVector& y, const MeasMatrix& r, RowMask mask = kAllRows) {
    MeasVector hx;
    measure_with_jacobian(model_, x_, hx, hx_);
    if constexpr (requires(const Model& m, const MeasVector& a) { m.residual(a, a); }) {
      workspace_.innovation() = model_.residual(y, hx);
    } else {
      workspace_.innovation() = y - hx;
    }
    bool ok = (mask & kAllRows) == kAllRows
                  ? workspace_.update_with_innovation(x_, p_, hx_, r)
                  : workspace_.update_rows(x_, p_, hx_, r, mask & kAllRows);
    if (ok) {
      if constexpr (requires(const Model& m, StateVector& s) { m.normalize(s); }) {
        model_.normalize(x_);
      }
    }
    return ok;
  }

  /// No measurement this step: x̂ = x⁻, P = P⁻.
  void skip() { workspace_.skip(); }

  const StateVector& state() const { return x_; }
  const StateMatrix& covariance() const { return p_; }
  /// Jacobians of the last predict (F_x, F_u), the last Q_k, and the last update's H_x.
  const StateMatrix& transition_jacobian() const { return fx_; }
  const InputJacobian& input_jacobian() const { return fu_; }
  const StateMatrix& process_noise() const { return q_; }
  const MeasJacobian& measurement_jacobian() const { return hx_; }
  /// Innovation, S, NIS, active rows of the last update (kalman.hpp).
  const kalman::KalmanWorkspace<N, M>& diagnostics() const { return workspace_; }
  bool last_update_ok() const { return workspace_.ok(); }
  bool last_predict_ok() const { return predict_ok_; }

 private:
  Model model_;
  StateVector x_;
  StateMatrix p_, fx_, q_ = StateMatrix::Zero();
  InputJacobian fu_;
  MeasJacobian hx_;
  kalman::KalmanWorkspace<N, M> workspace_;
  bool predict_ok_ = true;
};

}  // namespace fusegraph
