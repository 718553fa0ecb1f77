// A second implementation of AttitudeFilter (plugins/attitude/attitude_filter.hpp, equations
// (1)-(4)) written the long way, for attitude_reference_test.cc:
//   - the error dynamics as a dense 7×7 A, F = I + A·dt + A²·dt²/2 as a dense matrix product
//     (A³ = 0), P = F P Fᵀ + Q with Q dense;
//   - every measurement as a generic (H, R, y) and the Joseph-form update
//     P = (I − KH) P (I − KH)ᵀ + K R Kᵀ, K = P Hᵀ S⁻¹ (S inverted by LDLT);
//   - every quaternion exponential through Eigen::AngleAxisd, the tilt acquisition as an
//     axis-angle rotation (axis up × ẑ, angle atan2(|up × ẑ|, up·ẑ)) instead of FromTwoVectors;
//   - the same caps, clips, gates and reset rules as documented in the header.
// It reuses RestDetector, which attitude_components_test.cc checks on its own.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "../../plugins/attitude/attitude_filter.hpp"
#include "../../plugins/attitude/rest_detector.hpp"

namespace fusegraph::attitude_test {

using Mat7 = Eigen::Matrix<double, 7, 7>;
using Vec7 = Eigen::Matrix<double, 7, 1>;

/// exp of a rotation vector, through AngleAxisd.
inline Eigen::Quaterniond exp_rotation(const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  if (angle == 0.0) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, phi / angle));
}

/// The smallest rotation that takes the unit vector `from` onto +z, as an axis-angle.
inline Eigen::Quaterniond rotation_onto_up(const Eigen::Vector3d& from) {
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d axis = from.cross(z);
  const double s = axis.norm(), c = from.dot(z);
  if (s == 0.0) {
    return c > 0.0 ? Eigen::Quaterniond::Identity()
                   : Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
  }
  return Eigen::Quaterniond(Eigen::AngleAxisd(std::atan2(s, c), axis / s));
}

class ReferenceFilter {
 public:
  explicit ReferenceFilter(const attitude::AttitudeFilterParams& p) : p_(p), rest_(p.rest) {
    const double t2 = p.tau_acc * p.tau_acc;
    r_c_ = p.gravity * p.gravity * p.gyro_noise * p.gyro_noise * t2 * t2 / 4.0;  // eq. (3)
    clear();
  }

  attitude::SampleUse update(const Eigen::Vector3d& gyro, const Eigen::Vector3d* accel_in,
                             double dt, bool evidence, double nominal_dt) {
    using attitude::SampleUse;
    if (!in_range(gyro, p_.gyro_max)) return SampleUse::kRejected;
    if (initialized_ && !(dt > 0.0 && std::isfinite(dt))) return SampleUse::kRejected;
    const Eigen::Vector3d* accel =
        accel_in != nullptr && in_range(*accel_in, p_.accel_max) ? accel_in : nullptr;
    if (!initialized_ || dt > p_.max_gap) {
      rest_.reset();
      rest_.update(gyro, accel, dt);
      if (accel == nullptr) {
        if (initialized_) {
          P_(2, 2) = P_(3, 3) = p_.tilt_sigma_moving * p_.tilt_sigma_moving;
          acquiring_ = true;
        }
        return SampleUse::kRejected;
      }
      const bool still = evidence || quasi_static(gyro, *accel);
      acquire(*accel, still ? p_.tilt_sigma_still : p_.tilt_sigma_moving);
      acquiring_ = !still;
      last_gyro_ = gyro;
      return SampleUse::kReacquired;
    }
    if (acquiring_ && accel != nullptr && (evidence || quasi_static(gyro, *accel))) {
      acquire(*accel, p_.tilt_sigma_still);
      acquiring_ = false;
      rest_.update(gyro, accel, dt);
      last_gyro_ = gyro;
      return SampleUse::kReacquired;
    }
    const bool rest = rest_.update(gyro, accel, dt) && p_.rest_updates;

    // (1) attitude: one exponential per nominal period, the rate interpolated over drop-outs.
    int steps = 1;
    if (nominal_dt > 0.0 && dt > 1.5 * nominal_dt) {
      steps = static_cast<int>(std::min(32.0, std::round(dt / nominal_dt)));
    }
    const double h = dt / steps;
    for (int j = 1; j <= steps; ++j) {
      const double f = static_cast<double>(j) / steps;
      const Eigen::Vector3d w = (1.0 - f) * last_gyro_ + f * gyro - bias_;
      q_ = q_ * exp_rotation(w * h);
    }
    q_.normalize();
    last_gyro_ = gyro;
    const Eigen::Matrix3d r = q_.toRotationMatrix();

    // (2) the error dynamics, dense.
    Mat7 a = Mat7::Zero();
    a(0, 3) = p_.gravity;                   // δv̇_x =  g ε_y
    a(1, 2) = -p_.gravity;                  // δv̇_y = −g ε_x
    a.block<2, 3>(2, 4) = -r.topRows<2>();  // ε̇ = −R_xy δb
    const Mat7 f = Mat7::Identity() + a * dt + a * a * (dt * dt / 2.0);
    const Mat7 fpf = f * P_ * f.transpose();
    Mat7 q = Mat7::Zero();
    const double tilt_cap = p_.tilt_sigma_moving * p_.tilt_sigma_moving;
    const double bias_cap = p_.bias_sigma_init * p_.bias_sigma_init;
    for (int i = 2; i < 4; ++i) {
      if (fpf(i, i) < tilt_cap) q(i, i) = p_.gyro_noise * p_.gyro_noise * dt;
    }
    if (p_.estimate_bias) {
      for (int i = 4; i < 7; ++i) {
        if (fpf(i, i) < bias_cap) q(i, i) = p_.bias_random_walk * p_.bias_random_walk * dt;
      }
    }
    P_ = fpf + q;

    SampleUse use = SampleUse::kPropagated;
    if (accel != nullptr) {
      const Eigen::Vector2d aw = (r * *accel).head<2>();
      if (steps == 1 || !have_last_accel_) {
        v_ += aw * dt;
      } else {  // trapezoid-like weights of a linearly interpolated force over the sub-steps
        double wl = 0.0;
        for (int j = 1; j <= steps; ++j) wl += 1.0 - static_cast<double>(j) / steps;
        wl /= steps;  // = (steps − 1) / (2 steps)
        v_ += (wl * last_accel_world_ + (1.0 - wl) * aw) * dt;
      }
      last_accel_world_ = aw;
      have_last_accel_ = true;
      // (3) z = v̂ with R = r_c/dt, or the ZUPT noise at rest
      Eigen::Matrix<double, 2, 7> hv = Eigen::Matrix<double, 2, 7>::Zero();
      hv.leftCols<2>().setIdentity();
      const double noise = rest ? p_.rest_velocity_noise * p_.rest_velocity_noise / dt : r_c_ / dt;
      const Eigen::Matrix2d rv = noise * Eigen::Matrix2d::Identity();
      const Eigen::Vector2d y = v_;
      const Eigen::Matrix2d s = hv * P_ * hv.transpose() + rv;
      innovation_ = y;
      s_ = s;
      nis_ = y.dot(s.ldlt().solve(y));
      joseph<2>(hv, rv, y);
      use = SampleUse::kUpdated;
    }
    if (rest && p_.estimate_bias) {
      // (4) z = ω_lp − b̂ = −δb + n
      Eigen::Matrix<double, 3, 7> hb = Eigen::Matrix<double, 3, 7>::Zero();
      hb.rightCols<3>() = -Eigen::Matrix3d::Identity();
      const Eigen::Matrix3d rb =
          (p_.rest_bias_noise * p_.rest_bias_noise / dt) * Eigen::Matrix3d::Identity();
      joseph<3>(hb, rb, Eigen::Vector3d(rest_.gyro_lowpass() - bias_));
    }
    if (!q_.coeffs().allFinite() || !P_.allFinite() || !bias_.allFinite() || !v_.allFinite()) {
      clear();
      return SampleUse::kRejected;
    }
    return use;
  }

  bool initialized() const { return initialized_; }
  const Eigen::Quaterniond& orientation() const { return q_; }
  const Eigen::Vector3d& gyro_bias() const { return bias_; }
  const Mat7& covariance() const { return P_; }
  Eigen::Matrix3d bias_covariance() const { return P_.block<3, 3>(4, 4); }
  const Eigen::Vector2d& innovation() const { return innovation_; }
  const Eigen::Matrix2d& innovation_covariance() const { return s_; }
  double nis() const { return nis_; }
  bool at_rest() const { return rest_.at_rest(); }

 private:
  static bool in_range(const Eigen::Vector3d& v, double bound) {
    for (int i = 0; i < 3; ++i) {
      if (!std::isfinite(v(i)) || std::abs(v(i)) > bound) return false;
    }
    return true;
  }
  bool quasi_static(const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel) const {
    return std::abs(accel.norm() - p_.gravity) < p_.quasi_static_accel &&
           (gyro - bias_).norm() < p_.quasi_static_gyro;
  }
  void clear() {
    rest_.reset();
    q_.setIdentity();
    bias_ = p_.initial_bias;
    v_.setZero();
    have_last_accel_ = false;
    P_.setZero();
    innovation_.setZero();
    s_.setZero();
    nis_ = 0.0;
    initialized_ = false;
    acquiring_ = false;
  }
  void acquire(const Eigen::Vector3d& accel, double sigma) {
    const Eigen::Vector3d up = (q_ * accel).normalized();
    q_ = (rotation_onto_up(up) * q_).normalized();
    v_.setZero();
    const Eigen::Matrix3d pb = P_.block<3, 3>(4, 4);
    P_.setZero();
    P_(0, 0) = P_(1, 1) = r_c_ * 100.0;
    P_(2, 2) = P_(3, 3) = sigma * sigma;
    if (initialized_) {
      P_.block<3, 3>(4, 4) = pb;
    } else if (p_.estimate_bias) {
      P_.block<3, 3>(4, 4) = p_.bias_sigma_init * p_.bias_sigma_init * Eigen::Matrix3d::Identity();
    }
    initialized_ = true;
  }
  template <int M>
  void joseph(const Eigen::Matrix<double, M, 7>& h, const Eigen::Matrix<double, M, M>& r,
              const Eigen::Matrix<double, M, 1>& y) {
    const Eigen::Matrix<double, M, M> s = h * P_ * h.transpose() + r;
    const Eigen::Matrix<double, 7, M> k =
        (s.ldlt().solve(h * P_.transpose())).transpose();  // P Hᵀ S⁻¹ (S, P symmetric)
    const Mat7 ikh = Mat7::Identity() - k * h;
    P_ = ikh * P_ * ikh.transpose() + k * r * k.transpose();
    const Vec7 dx = k * y;
    // reset: v̂ −= δv̂, q̂ ← exp(−ε̂) ⊗ q̂, b̂ −= δb̂ (clipped)
    v_ -= dx.head<2>();
    q_ = (exp_rotation(-Eigen::Vector3d(dx(2), dx(3), 0.0)) * q_).normalized();
    if (p_.estimate_bias) {
      for (int i = 0; i < 3; ++i) {
        bias_(i) = std::clamp(bias_(i) - dx(4 + i), -p_.bias_max, p_.bias_max);
      }
    }
  }

  attitude::AttitudeFilterParams p_;
  attitude::RestDetector rest_;
  double r_c_ = 0.0;
  Eigen::Quaterniond q_;
  Eigen::Vector3d bias_, last_gyro_ = Eigen::Vector3d::Zero();
  Eigen::Vector2d v_, last_accel_world_ = Eigen::Vector2d::Zero();
  bool have_last_accel_ = false;
  Mat7 P_;
  Eigen::Vector2d innovation_;
  Eigen::Matrix2d s_;
  double nis_ = 0.0;
  bool initialized_ = false, acquiring_ = false;
};

}  // namespace fusegraph::attitude_test
