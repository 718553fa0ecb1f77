#include "kalman_filter_node.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "fusegraph/math/linear_system.hpp"
#include "fusegraph/plugin.hpp"

namespace fusegraph::kalman_filter {

namespace {

// Copies a configured matrix into `out`, symmetrising it (SPD parameters are symmetric to 1e-9
// relative; the filter's invariants want them exactly symmetric).
Eigen::MatrixXd symmetric(Eigen::MatrixXd m) {
  kalman::symmetrize(m);
  return m;
}

}  // namespace

void KalmanFilterNode::configure(const Params& p, Ports& ports) {
  const bool describing = p.describing();
  const std::string form =
      p.text("form", "discrete",
             "discrete (Phi, Gamma, H) or continuous (A, B, C, sample_time; exact discretisation)",
             {"discrete", "continuous"});
  const bool continuous = form == "continuous";
  Eigen::MatrixXd transition, input, observation, system_matrix;
  std::string transition_key = "Phi", input_key = "Gamma";
  double sample_time = 0.0;
  if (!continuous || describing) {
    transition = p.matrix("Phi", "discrete: state transition Φ (n×n)", {.square = true});
    const Eigen::Index n = transition.rows();
    input = p.matrix("Gamma", "discrete: input matrix Γ (n×p); given → input port u",
                     {.rows = static_cast<int>(n)}, Eigen::MatrixXd::Zero(n, 0));
    observation =
        p.matrix("H", "discrete: observation matrix H (m×n)", {.cols = static_cast<int>(n)});
  }
  if (continuous || describing) {
    transition_key = "A";
    input_key = "B";
    system_matrix = p.matrix("A", "continuous: system matrix A (n×n)", {.square = true});
    const Eigen::MatrixXd& a = system_matrix;
    const Eigen::Index n = a.rows();
    const Eigen::MatrixXd b =
        p.matrix("B", "continuous: input matrix B (n×p); given → input port u",
                 {.rows = static_cast<int>(n)}, Eigen::MatrixXd::Zero(n, 0));
    sample_time =
        p.required_number("sample_time", "continuous: sample time T", Check::positive(), "s");
    const Eigen::MatrixXd c =
        p.matrix("C", "continuous: output matrix C (m×n)", {.cols = static_cast<int>(n)});
    if (continuous && !describing) {
      try {
        const linear_system::DiscreteModel dm = linear_system::discretize(a, b, sample_time);
        transition = dm.phi;
        input = dm.gamma;
      } catch (const std::invalid_argument& e) {
        p.fail("A", e.what());
      }
      observation = c;
    }
  }
  if (describing) {  // neutral sizes for the listing
    transition = Eigen::MatrixXd::Identity(1, 1);
    input = Eigen::MatrixXd::Zero(1, 0);
    observation = Eigen::MatrixXd::Identity(1, 1);
  }
  const int n = static_cast<int>(transition.rows());
  const int m = static_cast<int>(observation.rows());
  const int np = static_cast<int>(input.cols());
  if (n == 0) p.fail(transition_key, "the state must have at least one component");
  if (m == 0) p.fail(continuous ? "C" : "H", "the measurement must have at least one row");
  has_input_ = np > 0;
  phi_ = transition;
  gamma_ = input;
  h_ = observation;

  d_mat_ = p.matrix("D", "feed-through D (m×p), needs an input", {.rows = m, .cols = np},
                    Eigen::MatrixXd::Zero(m, np));
  if (!describing && p.has("D") && np == 0)
    p.fail("D", "D needs an input (give " + input_key + ")");
  obs_offset_ = p.matrix("d", "observation offset d (m)", {.rows = m, .cols = 1},
                         Eigen::MatrixXd::Zero(m, 1));
  const bool has_qc = continuous && p.has("Qc");
  if (continuous || describing) {
    const Eigen::MatrixXd qc =
        p.matrix("Qc", "continuous: process noise spectral density Q_c (n×n, PSD) → Q by Van Loan",
                 {.rows = n, .cols = n, .spsd = true}, Eigen::MatrixXd::Zero(n, n));
    if (has_qc) {
      if (p.has("Q")) p.fail("Qc", "give either Q (discrete) or Qc (continuous), not both");
      try {
        q_ = linear_system::van_loan_process_noise(system_matrix, qc, sample_time);
      } catch (const std::invalid_argument& e) {
        p.fail("Qc", e.what());
      }
    }
  }
  if (!has_qc) {
    q_ =
        p.matrix("Q", "process noise covariance Q (n×n, SPD)", {.rows = n, .cols = n, .spd = true});
  }
  q_ = symmetric(q_);
  if (!describing && !kalman::is_symmetric_positive_definite(q_))
    p.fail(has_qc ? "Qc" : "Q", "process noise covariance is not positive definite");
  r_ = symmetric(p.matrix("R", "measurement noise covariance R (m×m, SPD)",
                          {.rows = m, .cols = m, .spd = true}));
  x0_ = p.matrix("x0", "initial state mean x0 (n)", {.rows = n, .cols = 1},
                 Eigen::MatrixXd::Zero(n, 1));
  p0_ = symmetric(p.matrix("P0", "initial state covariance P0 (n×n, SPD)",
                           {.rows = n, .cols = n, .spd = true}, Eigen::MatrixXd::Identity(n, n)));
  const std::string timing =
      p.text("input_timing", "previous",
             "previous: x[k|k-1] = Φx + Γu[k-1] (input of the previous row); current: Γu[k]",
             {"previous", "current"});
  previous_input_ = timing == "previous";
  if (describing) has_input_ = true;  // list the optional input too

  x_.resize(n);
  p_.resize(n, n);
  u_prev_ = Eigen::VectorXd::Zero(std::max(np, 1));
  u_now_ = Eigen::VectorXd::Zero(std::max(np, 1));
  y_corr_.resize(m);
  ws_ = kalman::KalmanWorkspace<Eigen::Dynamic, Eigen::Dynamic>(n, m);
  if (has_input_)
    ports.input("u", types::vector(std::max(np, 1)), u_in_, "input u[k] (with Gamma or B)");
  ports.input("y", types::vector(m), y_in_, "measurement y[k]; invalid → predict only");
  ports.output("state", types::vector(n), state_out_, "x[k|k]");
  ports.output("covariance", types::covariance(n), cov_out_, "P[k|k]");
  ports.output("innovation", types::vector(m), innov_out_, "y − ŷ[k|k−1]");
  ports.output("S", types::covariance(m), s_out_, "innovation covariance");
  ports.output("nis", types::kScalar, nis_out_, "normalised innovation squared");
}

void KalmanFilterNode::reset() {
  x_ = x0_;
  p_ = p0_;
  u_prev_.setZero();
  steps_ = 0;
}

void KalmanFilterNode::step(const Tick& tick) {
  // Current input (zero and counted when missing).
  bool u_now_valid = false;
  if (has_input_) {
    u_now_valid = u_in_.valid() && u_in_.value().allFinite();
    if (u_now_valid) {
      u_now_ = u_in_.value();
    } else {
      u_now_.setZero();
      ++missing_u_;
    }
  }
  // Predict from k−1 to k (not at k = 0: x0, P0 are the prior of x[0]).  ALGORITHM §4.1
  if (steps_ > 0) {
    if (has_input_) {
      const Eigen::VectorXd& u = previous_input_ ? u_prev_ : u_now_;
      ws_.predict(x_, p_, phi_, gamma_, u, q_);
    } else {
      ws_.predict(x_, p_, phi_, q_);
    }
  }
  if (has_input_) u_prev_ = u_now_;
  ++steps_;
  // Update with y[k] − D u[k] − d, if there is a finite measurement.
  bool updated = false;
  if (y_in_.valid() && y_in_.value().allFinite()) {
    y_corr_ = y_in_.value() - obs_offset_;
    if (has_input_) y_corr_.noalias() -= d_mat_ * u_now_;
    updated = ws_.update(x_, p_, y_corr_, h_, r_);
    if (!updated) ++refused_;
  } else {
    ++missing_y_;
    ws_.skip();
  }
  state_out_.set(x_, tick.time);
  cov_out_.set(p_.reshaped(), tick.time);
  if (updated) {
    innov_out_.set(ws_.innovation(), tick.time);
    s_out_.set(ws_.S().reshaped(), tick.time);
    nis_out_.set(ws_.nis(), tick.time);
  } else {
    innov_out_.invalidate(tick.time);
    s_out_.invalidate(tick.time);
    nis_out_.invalidate(tick.time);
  }
}

void KalmanFilterNode::report(Report& r) const {
  r.count("measurements_missing", missing_y_, "predict only (invalid, NaN or Inf measurement)");
  if (has_input_) r.count("inputs_missing", missing_u_, "input taken as zero");
  r.count("updates_refused", refused_, "S not positive definite or non-finite numbers");
}

}  // namespace fusegraph::kalman_filter

FUSEGRAPH_REGISTER_NODE(fusegraph::kalman_filter::KalmanFilterNode, "kalman_filter",
                        "generic linear Kalman filter (Joseph form, switched measurement)");
