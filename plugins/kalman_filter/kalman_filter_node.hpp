// kalman_filter: generic linear Kalman filter of any dimension (ALGORITHM §4.1).
//
//   x[k+1] = Φ x[k] + Γ u[k] + w,   w ~ N(0, Q)
//   y[k]   = H x[k] + D u[k] + d + v,   v ~ N(0, R)
//
//   kf:
//     type: kalman_filter
//     params:
//       form: discrete        # discrete (Φ, Γ, H) | continuous (A, B, C; dt from the stamps)
//       Phi: [[1, 0.01], [0, 1]]     # discrete: n×n transition (required)
//       Gamma: [[0], [0.01]]         # discrete: n×p input matrix (optional; declares input `u`)
//       H: [[1, 0]]                  # discrete: m×n observation (required)
//       # A, B, C                    # continuous: ẋ = A x + B u, y = C x + D u; discretised
//       #                            #   exactly over each step's dt (Φ = e^{A dt}, Γ = ∫e^{As}ds
//       B) # Qc: [[...]]                #   continuous process noise density → Q by Van Loan D:
//       [[0]]                     # m×p feed-through (optional, needs an input) d: [0] #
//       observation offset, m (optional, default 0) Q: [[1e-6, 0], [0, 1e-4]]    # n×n process
//       noise (SPD; with form continuous: or Qc) R: [[0.01]]                  # m×m measurement
//       noise (SPD) x0: [0, 0]                   # initial mean (default 0) P0: [[1, 0], [0, 1]] #
//       initial covariance (SPD, default I) input_timing: previous       # previous | current (see
//       below)
//
// Ports:
//   in  u           vector<p>      input, only declared when Γ (or B) is given
//   in  y           vector<m>      measurement; valid = false (or a NaN/Inf entry) → predict only
//   out state       vector<n>      x[k|k]
//   out covariance  covariance<n>  P[k|k] (row-major; symmetric)
//   out innovation  vector<m>      y − (H x[k|k−1] + D u + d); invalid when there was no update
//   out S           covariance<m>  H P[k|k−1] Hᵀ + R; invalid when there was no update
//   out nis         scalar         innovationᵀ S⁻¹ innovation; invalid when there was no update
//
// Step k (the sample at row k):
//   k = 0:  x[0|−1] = x0, P[0|−1] = P0 (no prediction: x0 is the prior of x[0]).
//   k ≥ 1:  x[k|k−1] = Φ x[k−1|k−1] + Γ u*,  P[k|k−1] = Φ P Φᵀ + Q, where
//           u* = u[k−1] (input_timing: previous — the input of row k−1 drives the transition
//           from k−1 to k, as in pykalman's transition offsets b[k]) or
//           u* = u[k]   (input_timing: current — the input arrives with the row it leads to).
//   then, if y[k] is valid and finite, the Joseph-form update with y[k] − D u[k] − d.
// A missing or non-finite input contributes Γ u* = 0 (counted). The filter never emits NaN: an
// update whose S is not SPD is refused (counted), and the prediction is kept.
// Time: the discrete form does not use the stamps (its sample time is in Φ, Γ, Q). The continuous
// form takes dt from the stamps of y (fusegraph::SampleClock): Φ, Γ (and Q from Qc by Van Loan,
// or Q·dt/T̄ when Q is given for one median sample T̄) for the step's own dt, the median dt's set
// computed once and kept, another dt's computed per step without allocation
// (continuous_discretizer.hpp); a repeated, backward or non-finite stamp skips the step (counted);
// a long gap (> max_gap_s) is counted and bridged exactly (an LTI model has no limit).
//
// Report: measurements_missing, inputs_missing, updates_refused.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "continuous_discretizer.hpp"
#include "fusegraph/math/kalman.hpp"
#include "fusegraph/math/sample_clock.hpp"
#include "fusegraph/node.hpp"

namespace fusegraph::kalman_filter {

class KalmanFilterNode final : public Node {
 public:
  void configure(const Params& p, Ports& ports) override;
  void start() override { reset(); }
  void step(const Tick& tick) override;
  void reset() override;
  void report(Report& r) const override;

 private:
  void discretize_for(double dt, double median);
  void compute(double dt, Eigen::MatrixXd& phi, Eigen::MatrixXd& gamma, Eigen::MatrixXd& q);

  // Model.
  Eigen::MatrixXd phi_, gamma_, h_, d_mat_, q_, r_, p0_;
  Eigen::VectorXd obs_offset_, x0_;
  bool previous_input_ = true;
  bool has_input_ = false;
  // Continuous form: time from the stamps.
  bool continuous_ = false, has_qc_ = false, use_other_ = false;
  double max_gap_s_ = 0.5;
  SampleClock clock_;
  ContinuousDiscretizer discretizer_;
  Eigen::MatrixXd q_given_;                            // Q of one median sample (no Qc)
  double cached_dt_ = 0.0, other_dt_ = 0.0;            // dt of (phi_, gamma_, q_) and of *_other_
  Eigen::MatrixXd phi_other_, gamma_other_, q_other_;  // a dt other than the median
  // State.
  Eigen::VectorXd x_;
  Eigen::MatrixXd p_;
  Eigen::VectorXd u_prev_, u_now_, y_corr_;
  std::int64_t steps_ = 0;
  kalman::KalmanWorkspace<Eigen::Dynamic, Eigen::Dynamic> ws_{1, 1};
  // Counters.
  std::int64_t missing_y_ = 0, missing_u_ = 0, refused_ = 0;
  // Ports.
  InputPort<Eigen::Dynamic> u_in_, y_in_;
  OutputPort<Eigen::Dynamic> state_out_, cov_out_, innov_out_, s_out_;
  OutputPort<1> nis_out_;
};

}  // namespace fusegraph::kalman_filter
