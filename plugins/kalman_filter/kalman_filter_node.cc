#include "kalman_filter_node.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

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
  const std::string form = p.text(
      "form", "discrete",
      "discrete (Phi, Gamma, H) or continuous (A, B, C; exact discretisation over each step's dt "
      "from the stamps of y)",
      {"discrete", "continuous"});
  const bool continuous = form == "continuous";
  continuous_ = continuous;
  Eigen::MatrixXd transition, input, observation, system_matrix, input_continuous;
  std::string transition_key = "Phi", input_key = "Gamma";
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
    const Eigen::MatrixXd c =
        p.matrix("C", "continuous: output matrix C (m×n)", {.cols = static_cast<int>(n)});
    if (continuous && !describing) {
      if (!a.allFinite()) p.fail("A", "A has non-finite entries");
      if (!b.allFinite()) p.fail("B", "B has non-finite entries");
      transition = Eigen::MatrixXd::Identity(n, n);  // replaced per step
      input = Eigen::MatrixXd::Zero(n, b.cols());
      input_continuous = b;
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
  Eigen::MatrixXd qc;
  if (continuous || describing) {
    qc = p.matrix("Qc", "continuous: process noise spectral density Q_c (n×n, PSD) → Q by Van Loan",
                  {.rows = n, .cols = n, .spsd = true}, Eigen::MatrixXd::Zero(n, n));
    if (has_qc && p.has("Q")) p.fail("Qc", "give either Q (discrete) or Qc (continuous), not both");
  }
  if (!has_qc) {
    q_ = p.matrix("Q",
                  "process noise covariance Q (n×n, SPD); with form continuous: of one median "
                  "sample, a step of dt gets Q·dt/(median dt)",
                  {.rows = n, .cols = n, .spd = true});
    q_ = symmetric(q_);
    if (!describing && !kalman::is_symmetric_positive_definite(q_))
      p.fail("Q", "process noise covariance is not positive definite");
  } else {
    q_ = Eigen::MatrixXd::Zero(n, n);  // replaced per step (Van Loan)
  }
  q_given_ = q_;
  has_qc_ = has_qc;
  phi_other_ = phi_;  // sized once: the per-step discretisation writes into these
  gamma_other_ = gamma_;
  q_other_ = q_;
  if (continuous && !describing) {
    discretizer_ =
        ContinuousDiscretizer(system_matrix, input_continuous, has_qc ? qc : Eigen::MatrixXd(0, 0));
    // Van Loan needs a PSD result on any dt; check it on a typical one (1 ms … 1 s).
    if (has_qc) {
      for (double dt : {1e-3, 1.0}) {
        discretizer_.discretize(dt);
        if (!discretizer_.process_noise().allFinite()) p.fail("Qc", "Van Loan Q is not finite");
      }
    }
  }
  max_gap_s_ = p.number("max_gap_s", 0.5,
                        "continuous: a longer gap between stamps is counted (the exact "
                        "discretisation bridges it: Φ, Γ, Q over the actual dt)",
                        Check::positive(), "s");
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
  clock_.configure(max_gap_s_);
  cached_dt_ = 0.0;
  other_dt_ = 0.0;
}

void KalmanFilterNode::discretize_for(double dt, double median) {
  // Φ, Γ, Q for this dt. The matrices of a dt at the median are kept (phi_, gamma_, q_), so a
  // regular log computes them once; any other dt (a jitter or a gap) is discretised into the
  // second set. Within kDtTolerance (relative) the matrices of a nearby dt are used as they are:
  // the stamps of a regular log differ in their last bits, and Φ changes by ~1e-6·‖A dt‖ there.
  constexpr double kDtTolerance = 1e-6;
  const auto close = [&](double a, double b) { return std::abs(a - b) <= kDtTolerance * b; };
  if (cached_dt_ > 0.0 && close(dt, cached_dt_)) {
    use_other_ = false;
    return;
  }
  if (!(cached_dt_ > 0.0 && close(median, cached_dt_)) && close(dt, median)) {
    compute(dt, phi_, gamma_, q_);  // the median moved (or the first step): recache, for this
    cached_dt_ = dt;                // dt itself (the median is rounded to 28 bits)
    use_other_ = false;
    return;
  }
  if (!(other_dt_ > 0.0 && close(dt, other_dt_))) {
    compute(dt, phi_other_, gamma_other_, q_other_);
    other_dt_ = dt;
  }
  use_other_ = true;
}

void KalmanFilterNode::compute(double dt, Eigen::MatrixXd& phi, Eigen::MatrixXd& gamma,
                               Eigen::MatrixXd& q) {
  discretizer_.discretize(dt);
  phi = discretizer_.phi();
  gamma = discretizer_.gamma();
  if (has_qc_) {
    q = discretizer_.process_noise();
  } else {
    q = q_given_ * (dt / clock_.median_dt());
  }
}

void KalmanFilterNode::step(const Tick& tick) {
  double t = tick.time;
  if (continuous_) {  // time from the stamps of y: skipped (and counted) unless they advance
    const SampleClock::Step s = clock_.tick(y_in_.stamp());
    if (!SampleClock::accepted(s)) return;
    t = clock_.stamp();
  }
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
    if (continuous_) discretize_for(clock_.dt(), clock_.median_dt());
    const Eigen::MatrixXd& phi = use_other_ ? phi_other_ : phi_;
    const Eigen::MatrixXd& gamma = use_other_ ? gamma_other_ : gamma_;
    const Eigen::MatrixXd& q = use_other_ ? q_other_ : q_;
    if (has_input_) {
      const Eigen::VectorXd& u = previous_input_ ? u_prev_ : u_now_;
      ws_.predict(x_, p_, phi, gamma, u, q);
    } else {
      ws_.predict(x_, p_, phi, q);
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
  state_out_.set(x_, t);
  cov_out_.set(p_.reshaped(), t);
  if (updated) {
    innov_out_.set(ws_.innovation(), t);
    s_out_.set(ws_.S().reshaped(), t);
    nis_out_.set(ws_.nis(), t);
  } else {
    innov_out_.invalidate(t);
    s_out_.invalidate(t);
    nis_out_.invalidate(t);
  }
}

void KalmanFilterNode::report(Report& r) const {
  r.count("measurements_missing", missing_y_, "predict only (invalid, NaN or Inf measurement)");
  if (has_input_) r.count("inputs_missing", missing_u_, "input taken as zero");
  r.count("updates_refused", refused_, "S not positive definite or non-finite numbers");
  if (continuous_) clock_.report(r);
}

}  // namespace fusegraph::kalman_filter

FUSEGRAPH_REGISTER_NODE(fusegraph::kalman_filter::KalmanFilterNode, "kalman_filter",
                        "generic linear Kalman filter (Joseph form, switched measurement)");
