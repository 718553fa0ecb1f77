// Node `adaptive_window` (see adaptive_window_node.hpp), ALGORITHM §4.2.
#include "adaptive_window_node.hpp"

#include <cmath>
#include <numbers>

#include "fusegraph/math/fast_math.hpp"
#include "fusegraph/math/rotation.hpp"
#include "fusegraph/plugin.hpp"

namespace fusegraph::hybrid {

void AdaptiveWindowNode::configure(const Params& p, Ports& ports) {
  from_accel_ =
      p.text("input", "accel", "accel: tilt from a vector3 specific force; tilt: vector<2>",
             {"accel", "tilt"}) == "accel";
  const double rate = p.number("rate", 200.0, "sample rate f_s", Check::positive(), "Hz");
  options_.period = 1.0 / rate;
  options_.fit =
      p.text("fit", "best", "end (end-fit) or best (least-squares slope)", {"end", "best"}) == "end"
          ? FoawFit::kEnd
          : FoawFit::kBest;
  options_.band = Eigen::Vector2d::Constant(p.number(
      "d", 7.5e-3, "uncertainty band d ≈ 5σ_θ (ALGORITHM §4.2)", Check::positive(), "rad"));
  options_.max_window = static_cast<int>(p.integer("N", 100, "window cap N (0.5 s at 200 Hz, §5.7)",
                                                   Check::range(1, 100000), "samples"));
  n_min_ = static_cast<int>(p.integer("n_min", options_.max_window / 4,
                                      "γ_aew needs n ≥ n_min (default N/4)", Check::at_least(1),
                                      "samples"));
  omega_max_ = p.number("omega_max", 1.0, "γ_aew needs |θ̇_aw| ≤ ω_max", Check::positive(), "rad/s");
  init_rest_ = static_cast<int>(std::lround(
      p.number("init_from_rest_s", 0.0,
               "set d = 5σ_θ per axis from the tilt noise of this much start-up rest (0 = off)",
               Check::nonnegative(), "s") *
      rate));
  if (from_accel_) {
    ports.input("accel", types::kVector3, accel_in_, "specific force, m/s²");
  } else {
    ports.input("tilt", types::vector(2), tilt_in_, "tilt [θ_a1, θ_a2], rad");
  }
  ports.optional_input("qri", types::kFlag, qri_in_, "quasi-static indicator; 0 clears the buffer");
  ports.output("rate", types::vector(2), rate_out_, "FOAW rate θ̇_aw, rad/s");
  ports.output("window", types::kScalar, window_out_, "window length n, samples");
  ports.output("gamma_aew", types::kFlag, gamma_out_, "γ_aew: the window estimate is usable");
}

void AdaptiveWindowNode::start() {
  ring_.resize(options_.max_window + 1);
  rest_.clear();
  last_.setZero();
  samples_ = valid_ = missing_ = 0;
}

void AdaptiveWindowNode::step(const Tick& tick) {
  ++samples_;
  Eigen::Vector2d tilt = Eigen::Vector2d::Zero();
  bool ok = false;
  double stamp = tick.time;
  if (from_accel_) {
    if (accel_in_.valid()) {
      const Eigen::Vector3d a = accel_in_.value();
      ok = a.allFinite() && a.squaredNorm() > 0.0;
      if (ok) tilt = fast_math::tilt_from_specific_force(a);  // §1.3, libm-free atan2
      stamp = accel_in_.stamp();
    }
  } else if (tilt_in_.valid()) {
    tilt = tilt_in_.value();
    ok = tilt.allFinite();
    stamp = tilt_in_.stamp();
  }
  if (!ok) ++missing_;
  if (ok && rest_.count() < init_rest_) {
    rest_.add(tilt);
    if (rest_.count() == init_rest_) options_.band = 5.0 * rest_.variance().cwiseSqrt();
  }
  const bool qri = ok && (!qri_in_.connected() || qri_in_.on());
  if (!qri) {
    ring_.clear();  // ALGORITHM §4.2 buffer rule
  } else {
    if (ring_.size() > 0) {
      const double step = tilt(0) - last_(0);  // wrap_angle is the identity below π
      tilt(0) = last_(0) + (std::abs(step) < std::numbers::pi ? step : rotation::wrap_angle(step));
    }
    last_ = tilt;
    ring_.push(tilt);
  }
  const FoawEstimate<2> est = foaw_estimate(ring_, options_);
  const bool gamma =
      est.window >= n_min_ && est.slope.cwiseAbs().maxCoeff() <= omega_max_;  // §4.2 γ_aew
  valid_ += gamma;
  rate_out_.set(est.slope, stamp);
  window_out_.set(static_cast<double>(est.window), stamp);
  gamma_out_.set(gamma ? 1.0 : 0.0, stamp);
}

void AdaptiveWindowNode::report(Report& r) const {
  r.count("samples", samples_);
  r.count("valid windows (γ_aew = 1)", valid_);
  if (missing_ > 0) r.count("input missing or non-finite", missing_, "buffer cleared");
}

}  // namespace fusegraph::hybrid

FUSEGRAPH_REGISTER_NODE(fusegraph::hybrid::AdaptiveWindowNode, "adaptive_window",
                        "FOAW tilt-rate estimator with the γ_aew switch (ALGORITHM §4.2)");
