// F3 angle filter, ALGORITHM §5.5 (see angle_filter.hpp).
#include "angle_filter.hpp"

#include <algorithm>
#include <numbers>

#include "fusegraph/math/fast_math.hpp"
#include "fusegraph/math/rotation.hpp"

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
  inv_c2_ = 1.0 / trig_.c2;
  trig_pred_ = trig_;
  inv_c2_pred_ = inv_c2_;
  rows_ = fast_math::zyx_entries(q_);
  double unused;
  pred_ok_ = fast_math::roll_pitch_sincos(rows_, &pred_, &unused);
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
  inv_c2_ = 1.0 / trig_.c2;
}

namespace {
constexpr double kHalfPi = std::numbers::pi / 2;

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
    // Estrin's scheme with reciprocal constants: this is on the filter's latency chain.
    const double x4 = x2 * x2;
    c = (1.0 - x2 * (1.0 / 2)) + x4 * ((1.0 / 24) - x2 * (1.0 / 720));
    s = x * ((1.0 - x2 * (1.0 / 6)) + x4 * ((1.0 / 120) - x2 * (1.0 / 5040)));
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
  const double a2 = sa * pred_.c1, a3 = -sa * pred_.s1;
  const double w = q_.w(), x = q_.x(), y = q_.y(), z = q_.z();
  const double w1 = w * ca - y * a2 - z * a3, x1 = x * ca + y * a3 - z * a2;
  const double y1 = w * a2 - x * a3 + y * ca, z1 = w * a3 + x * a2 + z * ca;
  fast_math::store_renormalized(w1 * cb - x1 * sb, x1 * cb + w1 * sb, y1 * cb + z1 * sb,
                                z1 * cb - y1 * sb, &q_);
  // sin/cos of θ⁻ + δ: sin δ = 2 sin(δ/2) cos(δ/2), cos δ = 1 − 2 sin²(δ/2).
  const double s_d1 = 2.0 * sb * cb, c_d1 = 1.0 - 2.0 * sb * sb;
  const double s_d2 = 2.0 * sa * ca, c_d2 = 1.0 - 2.0 * sa * sa;
  const rotation::RollPitchTrig<double> t{
      pred_.s1 * c_d1 + pred_.c1 * s_d1, pred_.c1 * c_d1 - pred_.s1 * s_d1,
      pred_.s2 * c_d2 + pred_.c2 * s_d2, pred_.c2 * c_d2 - pred_.s2 * s_d2};
  if (t.c2 >= 1e-6) {
    inv_c2_ = 1.0 / t.c2;
    trig_ = fast_math::clamp_pitch(t, &inv_c2_);
  } else {
    finish_step();  // at (or next to) gimbal lock: matrix_to_euler's rule, from q
  }
}

void AngleFilter::reinitialize_tilt(const Eigen::Vector3d& specific_force) {
  const double yaw = euler()(2);
  const Eigen::Vector2d tilt = rotation::tilt_from_specific_force<double>(specific_force);
  const std::int64_t refused = refused_;
  initialize(Eigen::Vector3d(tilt(0), tilt(1), yaw));
  refused_ = refused;
}

void AngleFilter::predict(const Eigen::Vector3d& omega_c, const Eigen::Matrix3d& e,
                          const Eigen::Matrix2d& p_d, double dt, double t2) {
  const double t = dt;
  if (config_.propagation == Propagation::kExact) {
    // Exact attitude propagation (ALGORITHM §13.2): quaternion exponential of ω_c·T.
    // fast_math: the same functions without libm trigonometry (results equal to rounding).
    fast_math::propagate_attitude_in_place(&q_, omega_c, t);
    rows_ = fast_math::zyx_entries(q_);
    pred_ok_ = fast_math::roll_pitch_sincos(rows_, &pred_, &inv_c2_pred_);
    if (pred_ok_) {
      trig_pred_ = fast_math::clamp_pitch(pred_, &inv_c2_pred_);
    } else {
      trig_pred_ = fast_math::roll_pitch_trig(rows_, q_);
      inv_c2_pred_ = 1.0 / trig_pred_.c2;
    }
    roll_pitch_known_ = yaw_known_ = false;  // computed from q when needed
  } else {
    // The seed's forward-Euler Euler-angle update (§1.2, §5.5): θ⁺ = θ + T·E(θ̄)·ω_c.
    euler_ += t * (e * omega_c);
    euler_(0) = wrap_angle(euler_(0));
    euler_(1) = std::clamp(euler_(1), -kMaxPitch, kMaxPitch);
    euler_(2) = wrap_angle(euler_(2));
    sync_quaternion();
  }
  // P⁻ = P + dt·T̄·Q_θ, Q_θ = (E Σ_ω Eᵀ)_12 + P_d + σ_fl² I  (ALGORITHM §5.5, T² = dt·T̄)
  const Eigen::Matrix2d q =
      kalman::project_covariance(e.topRows<2>(), config_.sigma_gyro, gyro_diagonal_);
  const double floor2 = config_.sigma_floor * config_.sigma_floor;
  const double p01 = p_(0, 1) + t2 * (q(0, 1) + 0.5 * (p_d(0, 1) + p_d(1, 0)));
  p_(0, 0) += t2 * (q(0, 0) + p_d(0, 0) + floor2);
  p_(1, 1) += t2 * (q(1, 1) + p_d(1, 1) + floor2);
  p_(0, 1) = p_(1, 0) = p01;  // symmetric by construction
}

bool AngleFilter::correct(double e0, double e1, const Eigen::Matrix2d& r, Eigen::Vector2d* delta) {
  // The kalman.hpp update (ALGORITHM §4.1, Joseph form, same refusal rule) written out for H = I
  // and symmetric 2×2 matrices: S = P⁻ + R, K = P⁻ S⁻¹ with the closed-form inverse of S.
  const double p00 = p_(0, 0), p01 = p_(0, 1), p11 = p_(1, 1);
  const double s00 = p00 + r(0, 0), s01 = p01 + r(0, 1), s11 = p11 + r(1, 1);
  s_ << s00, s01, s01, s11;
  const double det = s00 * s11 - s01 * s01;
  innovation_(0) = e0;
  innovation_(1) = e1;
  if (!(std::isfinite(e0 + e1) && std::isfinite(s00 + s01 + s11) && s00 > 0.0 && s11 > 0.0 &&
        det > 0.0))
    return false;
  const double inv_det = 1.0 / det;
  const double i00 = s11 * inv_det, i01 = -s01 * inv_det, i11 = s00 * inv_det;  // S⁻¹
  const double k00 = p00 * i00 + p01 * i01, k01 = p00 * i01 + p01 * i11;
  const double k10 = p01 * i00 + p11 * i01, k11 = p01 * i01 + p11 * i11;
  const double d0 = k00 * e0 + k01 * e1, d1 = k10 * e0 + k11 * e1;
  const double nis = e0 * (i00 * e0 + i01 * e1) + e1 * (i01 * e0 + i11 * e1);
  if (!std::isfinite(d0 + d1 + nis)) return false;
  // P = A P⁻ Aᵀ + K R Kᵀ with A = I − K.
  const double a00 = 1.0 - k00, a01 = -k01, a10 = -k10, a11 = 1.0 - k11;
  const double m00 = a00 * p00 + a01 * p01, m01 = a00 * p01 + a01 * p11;  // M = A P⁻
  const double m10 = a10 * p00 + a11 * p01, m11 = a10 * p01 + a11 * p11;
  const double n00 = k00 * r(0, 0) + k01 * r(0, 1), n01 = k00 * r(0, 1) + k01 * r(1, 1);  // K R
  const double n10 = k10 * r(0, 0) + k11 * r(0, 1), n11 = k10 * r(0, 1) + k11 * r(1, 1);
  const double q00 = m00 * a00 + m01 * a01 + n00 * k00 + n01 * k01;
  const double q11 = m10 * a10 + m11 * a11 + n10 * k10 + n11 * k11;
  const double q01 = 0.5 * ((m00 * a10 + m01 * a11 + n00 * k10 + n01 * k11) +
                            (m10 * a00 + m11 * a01 + n10 * k00 + n11 * k01));
  p_ << q00, q01, q01, q11;
  gain_ << k00, k01, k10, k11;
  nis_ = nis;
  (*delta)(0) = d0;
  (*delta)(1) = d1;
  return true;
}

bool AngleFilter::update(const Eigen::Vector3d& specific_force,
                         const Eigen::Matrix<double, 2, 3>& j) {
  // R_θ = J Σ_a Jᵀ + (σ_qs/g)² I  (ALGORITHM §5.5)
  Eigen::Matrix2d r = kalman::project_covariance(j, config_.sigma_accel, accel_diagonal_);
  r(0, 0) += qs2_;
  r(1, 1) += qs2_;
  updated_ = config_.propagation == Propagation::kExact ? update_exact(specific_force, r)
                                                        : update_euler(specific_force, r);
  if (!updated_) {
    ++refused_;
    nis_ = 0.0;
    finish_step();
  }
  return updated_;
}

bool AngleFilter::update_exact(const Eigen::Vector3d& f, const Eigen::Matrix2d& r) {
  Eigen::Vector2d delta;
  double e0, e1;
  if (pred_ok_ && fast_math::tilt_minus_roll_pitch(f, rows_, pred_, &e0, &e1)) {
    if (!correct(e0, e1, r, &delta)) return false;
    // Keep the pitch within [−π/2, π/2] (the ZYX range). |δ2| ≤ cos θ⁻2 ≤ π/2 − |θ⁻2| cannot
    // leave it; otherwise compare with the angle.
    if (std::abs(delta(1)) > pred_.c2) {
      const double pitch = std::atan2(pred_.s2, pred_.c2);
      delta(1) = std::clamp(pitch + delta(1), -kHalfPi, kHalfPi) - pitch;
    }
  } else {  // gimbal lock of q⁻ or f along x: through the Euler angles
    resolve_euler();
    const Eigen::Vector2d tilt = fast_math::tilt_from_specific_force(f);
    if (!correct(wrap_small(tilt(0) - euler_(0)), tilt(1) - euler_(1), r, &delta)) return false;
    delta(1) = std::clamp(euler_(1) + delta(1), -kHalfPi, kHalfPi) - euler_(1);
    pred_ = rotation::RollPitchTrig<double>{std::sin(euler_(0)), std::cos(euler_(0)),
                                            std::sin(euler_(1)), std::cos(euler_(1))};
  }
  apply_roll_pitch_correction(delta);
  roll_pitch_known_ = yaw_known_ = false;  // from q when asked
  return true;
}

bool AngleFilter::update_euler(const Eigen::Vector3d& f, const Eigen::Matrix2d& r) {
  const Eigen::Vector2d tilt = fast_math::tilt_from_specific_force(f);
  Eigen::Vector2d delta;
  if (!correct(wrap_small(tilt(0) - euler_(0)), tilt(1) - euler_(1), r, &delta)) return false;
  euler_(0) = wrap_angle(euler_(0) + delta(0));
  euler_(1) = std::clamp(euler_(1) + delta(1), -kMaxPitch, kMaxPitch);
  sync_quaternion();
  finish_step();
  return true;
}

void AngleFilter::skip() {
  updated_ = false;
  nis_ = 0.0;
  if (config_.propagation == Propagation::kExact) {
    trig_ = trig_pred_;  // q is the prediction, whose sin/cos predict() already has
    inv_c2_ = inv_c2_pred_;
  } else {
    finish_step();
  }
}

}  // namespace fusegraph::hybrid
