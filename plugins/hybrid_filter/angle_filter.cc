// F3 angle filter, ALGORITHM §5.5 (see angle_filter.hpp).
#include "angle_filter.hpp"

#include <algorithm>
#include <numbers>

#include "fusegraph/rotation.hpp"

namespace fusegraph::hybrid {

using rotation::kMaxPitch;
using rotation::wrap_angle;

void AngleFilter::reset() { initialize(Eigen::Vector3d::Zero()); }

void AngleFilter::initialize(const Eigen::Vector3d& euler) {
  euler_ = euler;
  if (config_.propagation == Propagation::kEuler) {
    euler_(1) = std::clamp(euler_(1), -kMaxPitch, kMaxPitch);
  }
  sync_quaternion();
  p_ = config_.p0 * Eigen::Matrix2d::Identity();
  innovation_.setZero();
  s_.setZero();
  gain_.setZero();
  nis_ = 0.0;
  updated_ = false;
  refused_ = 0;
}

void AngleFilter::sync_quaternion() { q_ = rotation::euler_to_quaternion<double>(euler_); }

void AngleFilter::predict(const Eigen::Vector3d& omega_c, const Eigen::Matrix3d& e,
                          const Eigen::Matrix2d& p_d) {
  const double t = config_.period;
  if (config_.propagation == Propagation::kExact) {
    // Exact attitude propagation (ALGORITHM §13.2): quaternion exponential of ω_c·T.
    q_ = rotation::propagate_attitude<double>(q_, omega_c, t);
    euler_ = rotation::quaternion_to_euler<double>(q_);
  } else {
    // The seed's forward-Euler Euler-angle update (§1.2, §5.5): θ⁺ = θ + T·E(θ̄)·ω_c.
    euler_ += t * (e * omega_c);
    euler_(0) = wrap_angle(euler_(0));
    euler_(1) = std::clamp(euler_(1), -kMaxPitch, kMaxPitch);
    euler_(2) = wrap_angle(euler_(2));
    sync_quaternion();
  }
  // Q_θ = T²·[(E Σ_ω Eᵀ)_12 + P_d + σ_fl² I]  (ALGORITHM §5.5)
  const Eigen::Matrix<double, 2, 3> e12 = e.topRows<2>();
  Eigen::Matrix2d q = e12 * config_.sigma_gyro * e12.transpose() + p_d;
  q.diagonal().array() += config_.sigma_floor * config_.sigma_floor;
  p_ += (t * t) * q;
  kalman::symmetrize(p_);
}

bool AngleFilter::update(const Eigen::Vector2d& tilt, const Eigen::Matrix<double, 2, 3>& j) {
  // R_θ = J Σ_a Jᵀ + (σ_qs/g)² I  (ALGORITHM §5.5)
  Eigen::Matrix2d r = j * config_.sigma_accel * j.transpose();
  const double qs = config_.sigma_qs / config_.gravity;
  r.diagonal().array() += qs * qs;
  Eigen::Vector2d x = euler_.head<2>();
  ws_.innovation() = Eigen::Vector2d(wrap_angle(tilt(0) - x(0)), tilt(1) - x(1));
  innovation_ = ws_.innovation();
  updated_ = ws_.update_with_innovation(x, p_, Eigen::Matrix2d::Identity(), r);
  s_ = ws_.S();
  if (!updated_) {
    ++refused_;
    nis_ = 0.0;
    return false;
  }
  gain_ = ws_.gain();
  nis_ = ws_.nis();
  euler_(0) = wrap_angle(x(0));
  euler_(1) = x(1);
  if (config_.propagation == Propagation::kEuler) {
    euler_(1) = std::clamp(euler_(1), -kMaxPitch, kMaxPitch);
  } else {
    euler_(1) = std::clamp(euler_(1), -std::numbers::pi / 2, std::numbers::pi / 2);
  }
  sync_quaternion();
  return true;
}

void AngleFilter::skip() {
  updated_ = false;
  nis_ = 0.0;
}

}  // namespace fusegraph::hybrid
