// Mechanical shock: the bound on the unmodelled rotation (and velocity) an impact leaves in an
// attitude estimate (issue 13 item 3; ALGORITHM §13 lessons 3 and 5: a detected fault grows the
// covariance by a bounded amount, so that the accelerometer pulls the tilt back at once instead
// of over the filter's steady-state time constant).
//
// A shock is a collision: a pulse of specific force that is both high and narrow. A pulse is a
// run of samples with | ‖a‖ − g | above threshold/2 (its half height); it is a shock when it
// peaks above `threshold` (m/s²) and lasts at most `max_width` (s, first to last sample). Both
// are physical: a rigid contact lasts milliseconds to tens of them, while a body's own motion is
// band-limited to ≲ 10 Hz. A walking heel strike peaks near 3 g (the simulator's at 10–30 m/s²),
// below the default 5 g; dev BROAD's hand-held fast translations reach 9 g, but in pulses at
// least 81 ms wide at half height, so they are motion (the test must not fire there: a wide tilt
// variance in such motion lets its accelerations pull the tilt off, 0.37° → 38° on trial 16);
// its tapping trial's taps are shocks (under 20 ms).
//
// During a shock the gyro's readings are not trusted to be the body's rotation (a MEMS gyro's
// proof mass is shaken too: g-sensitivity, ringing, saturation of its internal stages), nor is
// the specific force a motion the filter's model knows. Over the pulse's samples k,
//   θ  = Σ ‖ω_k − b̂‖·dt_k        (rad)  bounds the rotation it can have left in the attitude
//   Δv = ‖Σ f_h,k·dt_k‖           (m/s)  the horizontal velocity its specific force f_h added
// The bounds are handed over only on a debounced return to quasi-static (ALGORITHM §13 lesson
// 5: fire an inflation only then, and bound it): right after a shock the accelerometer rings and
// the body reacts, so a wide tilt variance at once lets those accelerations pull the tilt off
// (dev BROAD's tapping trial: 0.38° → 2.7°); once the caller's quasi-static evidence has held
// for `settle` seconds, update() returns true and an estimator adds rotation()² to each tilt
// variance (and velocity()² to each velocity variance). Shocks before that add up: θ² and Δv add,
// and a velocity estimate has also integrated the tilt error since, g·θ·t (t from the shock to
// the hand-over), which velocity() includes.
//
// Invariants: rotation() and velocity() finite and ≥ 0 for finite inputs; update() never true
// with threshold ≤ 0 (off); no allocation.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace fusegraph {

class ShockDetector {
 public:
  /// `threshold`: m/s² of | ‖a‖ − g | at the peak (≤ 0: off); `max_width`, `settle`: s;
  /// `gravity`: m/s²; `max_wait`: s after the last shock without the hand-over after which the
  /// bounds are dropped (∞: never).
  explicit ShockDetector(double threshold = 5.0 * 9.80665, double max_width = 0.05,
                         double settle = 0.5, double gravity = 9.81,
                         double max_wait = std::numeric_limits<double>::infinity())
      : threshold_(threshold),
        max_width_(max_width),
        settle_(settle),
        gravity_(gravity),
        max_wait_(max_wait) {}

  void reset() {
    in_pulse_ = false;
    pending_ = false;
    theta2_ = theta_ = dv_sum_ = since_ = quiet_ = 0.0;
    rotation_ = velocity_ = 0.0;
    shocks_ = 0;
  }

  /// One sample: its specific force (m/s²), the bias-corrected body rate integrated over it
  /// (rad/s), its dt (s), its horizontal specific force in the world frame (m/s²; zero when the
  /// caller has no velocity state) and whether it is quasi-static (the caller's evidence). True
  /// when the bounds of the shocks since the last hand-over are handed over now.
  bool update(const Eigen::Vector3d& accel, const Eigen::Vector3d& rate, double dt,
              const Eigen::Vector2d& horizontal, bool quasi_static) {
    if (!(threshold_ > 0.0)) return false;
    const double excess = std::abs(accel.norm() - gravity_);
    if (excess > 0.5 * threshold_) {
      if (!in_pulse_) {
        in_pulse_ = true;
        width_ = peak_ = theta_pulse_ = 0.0;
        dv_pulse_.setZero();
      } else {
        width_ += dt;
      }
      peak_ = std::max(peak_, excess);
      theta_pulse_ += rate.norm() * dt;
      dv_pulse_ += horizontal * dt;
      quiet_ = 0.0;
      return false;
    }
    if (in_pulse_) {
      in_pulse_ = false;
      if (peak_ > threshold_ && width_ <= max_width_) {  // a shock has ended
        ++shocks_;
        pending_ = true;
        theta2_ += theta_pulse_ * theta_pulse_;
        theta_ += theta_pulse_;
        dv_sum_ += dv_pulse_.norm();
        quiet_ = 0.0;
      }
    }
    if (!pending_) return false;
    since_ += dt;
    if (since_ > max_wait_) {  // no return to quasi-static: dropped
      pending_ = false;
      theta2_ = theta_ = dv_sum_ = since_ = 0.0;
      return false;
    }
    quiet_ = quasi_static ? quiet_ + dt : 0.0;
    if (quiet_ < settle_) return false;
    rotation_ = std::sqrt(theta2_);
    velocity_ = dv_sum_ + gravity_ * theta_ * since_;
    pending_ = false;
    theta2_ = theta_ = dv_sum_ = since_ = 0.0;
    return true;
  }

  /// θ (rad) and the velocity bound (m/s) of the last hand-over.
  double rotation() const { return rotation_; }
  double velocity() const { return velocity_; }
  /// Whether a shock's bounds are waiting to be handed over (the accelerometer is no reference
  /// yet). A pulse in progress is not yet known to be a shock: false.
  bool pending() const { return pending_; }
  /// Shocks ended since reset().
  std::int64_t shocks() const { return shocks_; }

 private:
  double threshold_, max_width_, settle_, gravity_, max_wait_;
  bool in_pulse_ = false, pending_ = false;
  double width_ = 0.0, peak_ = 0.0, theta_pulse_ = 0.0;
  Eigen::Vector2d dv_pulse_ = Eigen::Vector2d::Zero();
  double theta2_ = 0.0, theta_ = 0.0, dv_sum_ = 0.0, since_ = 0.0, quiet_ = 0.0;
  double rotation_ = 0.0, velocity_ = 0.0;
  std::int64_t shocks_ = 0;
};

}  // namespace fusegraph
