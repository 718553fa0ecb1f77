// F3 angle filter, ALGORITHM §5.5 (see angle_filter.hpp).
#include "angle_filter.hpp"

#include <algorithm>
#include <numbers>

#include "fusegraph/fast_math.hpp"
#include "fusegraph/rotation.hpp"

namespace fusegraph::hybrid {

using rotation::kMaxPitch;
using rotation::wrap_angle;

void AngleFilter::reset() {
  gyro_diagonal_ = kalman::is_diagonal(config_.sigma_gyro);
  accel_diagonal_ = kalman::is_diagonal(config_.sigma_accel);
  const double qs = config_.sigma_qs / config_.gravity;
  qs2_ = qs * qs;
  initialize(Eigen::Vector3d::Zero());
}

void AngleFilter::initialize(const Eigen::Vector3d& euler) {
  euler_ = euler;
  roll_pitch_known_ = yaw_known_ = true;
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

void AngleFilter::resolve_euler() const {
  const fast_math::ZyxEntries r = fast_math::zyx_entries(q_);
  const Eigen::Vector3d e = fast_math::euler_from_entries(r, q_);
  if (!roll_pitch_known_) euler_.head<2>() = e.head<2>();
  if (!yaw_known_) euler_(2) = e(2);
  roll_pitch_known_ = yaw_known_ = true;
}

void AngleFilter::finish_step() {
  if (config_.propagation == Propagation::kExact) {
    trig_ = fast_math::roll_pitch_trig(fast_math::zyx_entries(q_), q_);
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
  // q ⊗ qa ⊗ qb written out with the zero components of qa = (ca, 0, a2, a3), qb = (cb, sb, 0, 0).
  const double a2 = sa * trig_pred_.c1, a3 = -sa * trig_pred_.s1;
  const double w = q_.w(), x = q_.x(), y = q_.y(), z = q_.z();
  const double w1 = w * ca - y * a2 - z * a3, x1 = x * ca + y * a3 - z * a2;
  const double y1 = w * a2 - x * a3 + y * ca, z1 = w * a3 + x * a2 + z * ca;
  const Eigen::Vector4d c(x1 * cb + w1 * sb, y1 * cb + z1 * sb, z1 * cb - y1 * sb,
                          w1 * cb - x1 * sb);  // Eigen's (x, y, z, w) order
  q_.coeffs() = fast_math::renormalized(c);
}

void AngleFilter::predict(const Eigen::Vector3d& omega_c, const Eigen::Matrix3d& e,
                          const Eigen::Matrix2d& p_d) {
  const double t = config_.period;
  if (config_.propagation == Propagation::kExact) {
    // Exact attitude propagation (ALGORITHM §13.2): quaternion exponential of ω_c·T.
    // fast_math: the same functions without libm trigonometry (results equal to rounding).
    q_ = fast_math::propagate_attitude(q_, omega_c, t);
    trig_pred_ = fast_math::roll_pitch_trig(fast_math::zyx_entries(q_), q_);
    roll_pitch_known_ = yaw_known_ = false;  // computed from q when needed
  } else {
    // The seed's forward-Euler Euler-angle update (§1.2, §5.5): θ⁺ = θ + T·E(θ̄)·ω_c.
    euler_ += t * (e * omega_c);
    euler_(0) = wrap_angle(euler_(0));
    euler_(1) = std::clamp(euler_(1), -kMaxPitch, kMaxPitch);
    euler_(2) = wrap_angle(euler_(2));
    sync_quaternion();
  }
  // Q_θ = T²·[(E Σ_ω Eᵀ)_12 + P_d + σ_fl² I]  (ALGORITHM §5.5)
  Eigen::Matrix2d q =
      kalman::project_covariance(e.topRows<2>(), config_.sigma_gyro, gyro_diagonal_) + p_d;
  q.diagonal().array() += config_.sigma_floor * config_.sigma_floor;
  p_ += (t * t) * q;
  kalman::symmetrize(p_);
}

bool AngleFilter::update(const Eigen::Vector2d& tilt, const Eigen::Matrix<double, 2, 3>& j) {
  // R_θ = J Σ_a Jᵀ + (σ_qs/g)² I  (ALGORITHM §5.5)
  Eigen::Matrix2d r = kalman::project_covariance(j, config_.sigma_accel, accel_diagonal_);
  r.diagonal().array() += qs2_;
  if (!roll_pitch_known_) {  // the predicted roll and pitch (ZYX of q⁻)
    const fast_math::ZyxEntries q_rows = fast_math::zyx_entries(q_);
    const double cos_pitch = std::sqrt(q_rows.r00 * q_rows.r00 + q_rows.r10 * q_rows.r10);
    if (cos_pitch < 1e-12) {
      resolve_euler();  // gimbal lock: matrix_to_euler's rule
    } else {
      euler_(0) = fast_math::atan2(q_rows.r21, q_rows.r22);
      euler_(1) = fast_math::atan2(-q_rows.r20, cos_pitch);
      roll_pitch_known_ = true;
    }
  }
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
    s_inv *= 1.0 / det;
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
