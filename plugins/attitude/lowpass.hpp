// ButterworthLowpass: the 2nd-order Butterworth low-pass ẍ + √2·ω·ẋ + ω²·x = ω²·u of a 3-vector,
// with ω = √2/τ (the cut-off of VQF's inertial-frame low-pass for time constant τ, ALGORITHM
// §13.6), discretised exactly for each step's own dt with the input held over the step:
//   z = [x, ẋ],  z ← Φ(dt) z + Γ(dt) u,  Φ = exp(A dt),  Γ = A⁻¹ (Φ − I) B
// In closed form, with σ = ν = ω/√2 (ζ = 1/√2) and c = cos νdt, s = sin νdt, e = exp(−σdt):
//   Φ = e [[c + s, s/ν], [−(ω²/ν) s, c − s]],  Γ = [1 − e(c + s), (ω²/ν) e s]
// (the step response: the first row of Γ is x after a unit step from rest).
// Irregular and dropped samples therefore need no change; a regular log pays for the
// coefficients once. The attitude smoother runs it forwards, then backwards (zero phase).
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace fusegraph::attitude {

class ButterworthLowpass {
 public:
  explicit ButterworthLowpass(double tau) : omega_(std::sqrt(2.0) / tau) {}

  /// Steady state at x0 (ẋ = 0), holding x0 as the input.
  void start(const Eigen::Vector3d& x0) {
    x_ = x0;
    rate_.setZero();
    input_ = x0;
  }
  /// The input held over the next step.
  void hold(const Eigen::Vector3d& u) { input_ = u; }
  /// Advances by dt seconds.
  void step(double dt) {
    if (std::abs(dt - dt_) > 1e-9 * dt) coefficients(dt);  // regular logs: once
    const Eigen::Vector3d x = phi_(0, 0) * x_ + phi_(0, 1) * rate_ + gamma_(0) * input_;
    rate_ = phi_(1, 0) * x_ + phi_(1, 1) * rate_ + gamma_(1) * input_;
    x_ = x;
  }
  const Eigen::Vector3d& output() const { return x_; }

 private:
  void coefficients(double dt) {
    dt_ = dt;
    const double nu = omega_ / std::sqrt(2.0);
    const double e = std::exp(-nu * dt), c = std::cos(nu * dt), s = std::sin(nu * dt);
    const double k = omega_ * omega_ / nu;
    phi_ << e * (c + s), e * s / nu, -k * e * s, e * (c - s);
    gamma_ << 1.0 - e * (c + s), k * e * s;
  }

  double omega_;
  double dt_ = -1.0;
  Eigen::Matrix2d phi_ = Eigen::Matrix2d::Identity();
  Eigen::Vector2d gamma_ = Eigen::Vector2d::Zero();
  Eigen::Vector3d x_ = Eigen::Vector3d::Zero(), rate_ = Eigen::Vector3d::Zero(),
                  input_ = Eigen::Vector3d::Zero();
};

}  // namespace fusegraph::attitude
