// F3 angle filter, ALGORITHM §5.5 (see angle_filter.hpp).
#include "angle_filter.hpp"

#include <algorithm>
#include <numbers>

#include "fusegraph/fast_math.hpp"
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
  trig_ = rotation::roll_pitch_trig<double>(euler_);
  trig_pred_ = trig_;
  p_ = config_.p0 * Eigen::Matrix2d::Identity();
  innovation_.setZero();
  s_.setZero();
  gain_.setZero();
  nis_ = 0.0;
  updated_ = false;
  refused_ = 0;
}

void AngleFilter::sync_quaternion() { q_ = rotation::euler_to_quaternion<double>(euler_); }

void AngleFilter::finish_step() {
  if (config_.propagation == Propagation::kExact) {
    trig_ = rotation::roll_pitch_trig(q_.toRotationMatrix());
  } else {
    trig_ = rotation::roll_pitch_trig<double>(euler_);
  }
}

namespace {
// Angle wrapped to (−π, π] for |a| < 3π (innovations and corrected roll: one revolution at most),
// without the cost of std::remainder.
inline double wrap_small(double a) {
  constexpr double kPi = std::numbers::pi;
  if (a > kPi) return a - 2.0 * kPi;
  if (a <= -kPi) return a + 2.0 * kPi;
  return a;
}

// [cos(x), sin(x)] for the half angles of small corrections: a Taylor series below 1e-2 (error
// < x⁸/8! ≈ 2e-21), std:: functions above.
inline void half_angle(double angle, double& c, double& s) {
  const double x = 0.5 * angle, x2 = x * x;
  if (std::abs(x) < 1e-2) {
    // Multiplications by the reciprocal constants: a division each costs ~13 cycles.
    c = 1.0 - x2 * 0.5 * (1.0 - x2 * (1.0 / 12.0) * (1.0 - x2 * (1.0 / 30.0)));
    s = x * (1.0 - x2 * (1.0 / 6.0) * (1.0 - x2 * (1.0 / 20.0) * (1.0 - x2 * (1.0 / 42.0))));
  } else {
    c = std::cos(x);
    s = std::sin(x);
  }
}
}  // namespace

void AngleFilter::apply_roll_pitch_correction(const Eigen::Vector2d& delta) {
  double ca, sa, cb, sb;
  half_angle(delta(1), ca, sa);  // δ2 about Rx(−θ1)·ŷ = (0, cosθ1, −sinθ1)
  half_angle(delta(0), cb, sb);  // δ1 about x̂
  const Eigen::Quaterniond qa(ca, 0.0, sa * trig_pred_.c1, -sa * trig_pred_.s1);
  const Eigen::Quaterniond qb(cb, sb, 0.0, 0.0);
  q_ = q_ * qa * qb;
  q_.normalize();
}

void AngleFilter::predict(const Eigen::Vector3d& omega_c, const Eigen::Matrix3d& e,
                          const Eigen::Matrix2d& p_d) {
  const double t = config_.period;
  if (config_.propagation == Propagation::kExact) {
    // Exact attitude propagation (ALGORITHM §13.2): quaternion exponential of ω_c·T.
    // fast_math: the same functions without libm trigonometry (results equal to rounding).
    q_ = fast_math::propagate_attitude(q_, omega_c, t);
    const Eigen::Matrix3d r = q_.toRotationMatrix();
    euler_ = fast_math::matrix_to_euler(r);
    trig_pred_ = rotation::roll_pitch_trig(r);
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
  const Eigen::Vector2d e(wrap_small(tilt(0) - x(0)), tilt(1) - x(1));
  innovation_ = e;
  // The kalman.hpp update (ALGORITHM §4.1, Joseph form, same refusal rule) written out for H = I
  // and 2×2 matrices: S = P⁻ + R, K = P⁻ S⁻¹ with the closed-form inverse of S.
  Eigen::Matrix2d s = p_ + r;
  kalman::symmetrize(s);
  s_ = s;
  const double det = s(0, 0) * s(1, 1) - s(0, 1) * s(0, 1);
  updated_ = false;
  if (e.allFinite() && s.allFinite() && s(0, 0) > 0.0 && s(1, 1) > 0.0 && det > 0.0) {
    Eigen::Matrix2d s_inv;
    s_inv << s(1, 1), -s(0, 1), -s(0, 1), s(0, 0);
    s_inv /= det;
    const Eigen::Matrix2d k = p_ * s_inv;
    const Eigen::Vector2d dx = k * e;
    const double nis = e.dot(s_inv * e);
    if (dx.allFinite() && std::isfinite(nis)) {
      x += dx;
      const Eigen::Matrix2d a = Eigen::Matrix2d::Identity() - k;  // I − K H
      p_ = a * p_ * a.transpose() + k * r * k.transpose();
      kalman::symmetrize(p_);
      gain_ = k;
      nis_ = nis;
      updated_ = true;
    }
  }
  if (!updated_) {
    ++refused_;
    nis_ = 0.0;
    finish_step();
    return false;
  }
  Eigen::Vector2d delta = x - euler_.head<2>();
  if (config_.propagation == Propagation::kEuler) {
    euler_(0) = wrap_angle(x(0));
    euler_(1) = std::clamp(x(1), -kMaxPitch, kMaxPitch);
    sync_quaternion();
  } else {
    // Keep the pitch within [−π/2, π/2] (the ZYX range), then rotate q by the correction.
    constexpr double kHalfPi = std::numbers::pi / 2;
    delta(1) = std::clamp(x(1), -kHalfPi, kHalfPi) - euler_(1);
    apply_roll_pitch_correction(delta);
    euler_(0) = wrap_small(euler_(0) + delta(0));
    euler_(1) += delta(1);
  }
  finish_step();
  return true;
}

void AngleFilter::skip() {
  updated_ = false;
  nis_ = 0.0;
  if (config_.propagation == Propagation::kExact) {
    trig_ = trig_pred_;  // q is the prediction, whose sin/cos predict() already has
  } else {
    finish_step();
  }
}

}  // namespace fusegraph::hybrid
