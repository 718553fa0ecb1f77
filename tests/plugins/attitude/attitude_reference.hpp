// A second implementation of AttitudeFilter (plugins/attitude/attitude_filter.hpp, equations
// (1)-(4), README "Equations") written the long way, for attitude_filter_reference_test.cc:
//   - the error dynamics as a dense 7×7 A per sample, F_k = I + A_k·dt + A_k²·dt²/2 (A³ = 0), and
//     the transition of a correction interval as the dense product F = F_N ⋯ F_1 of its samples;
//   - the tilt process noise of the interval as the integral Q = ∫ Φ(T, s) Q_c Φ(T, s)ᵀ ds over
//     its samples, Φ(T, s) = F_N ⋯ F_{j+1} F_j(t_j − s) dense, by Simpson's rule on each sample
//     (the integrand is quadratic in s: the ε columns of F_j(h) are linear in h, so the rule is
//     exact), instead of ErrorCovariance's closed form; the bias random walk as the plugin models
//     it, one step of variance q_b·T per interval (the O(q_b T²) coupling into ε and δv it leaves
//     out is bounded in attitude_error_covariance_test.cc);
//   - every measurement as a generic (H, R, y) and the Joseph-form update
//     P = (I − KH) P (I − KH)ᵀ + K R Kᵀ, K = P Hᵀ S⁻¹ (S by LDLT), R = r/T for the interval T;
//   - the start of the Kalman filter at the loop's steady state as the fixed point of the
//     continuous Riccati equation Ṗ = AP + PAᵀ + Q_c − P Hᵀ R_c⁻¹ H P of the (δv, ε) block,
//     integrated by RK4 to convergence (not the plugin's closed form);
//   - the acquisition with the gyro frame q_g integrated on its own and q̂ = rot(mean) ⊗ q_g,
//     rot the axis-angle rotation (axis f × ẑ, angle atan2(|f × ẑ|, f·ẑ)) instead of
//     FromTwoVectors of a running correction;
//   - the accelerometer delay as the dense matrix (I − d·[ω − b̂]×) applied to a (the first-order
//     rotation of the README's eq. (1)), in the loop and in the acquisition alike;
//   - every quaternion exponential through Eigen::AngleAxisd;
//   - the same caps, clips, gates and reset rules as documented in the header.
// It reuses RestDetector (fusegraph/math/rest_detector.hpp), which tests/math/rest_detector_test.cc
// checks on its own.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "attitude_filter.hpp"
#include "attitude_reference_math.hpp"
#include "fusegraph/math/rest_detector.hpp"

namespace fusegraph::attitude_test {

class ReferenceFilter {
 public:
  explicit ReferenceFilter(const attitude::AttitudeFilterParams& p) : p_(p), rest_(p.rest) {
    const double t2 = p.tau_acc * p.tau_acc;
    r_c_ = p.gravity * p.gravity * p.gyro_noise * p.gyro_noise * t2 * t2 / 4.0;  // eq. (3)
    steady_ = steady_state_covariance(p.gravity, p.gyro_noise * p.gyro_noise, r_c_);
    clear();
  }

  attitude::SampleUse update(const Eigen::Vector3d& gyro, const Eigen::Vector3d* accel_in,
                             double dt, bool evidence, double nominal_dt) {
    using attitude::SampleUse;
    corrected_ = false;  // "whether the last update() applied the pseudo-measurement v̂ = 0"
    loop_ran_ = false;
    if (!in_range(gyro, p_.gyro_max)) return SampleUse::kRejected;
    if (initialized_ && !(dt > 0.0 && std::isfinite(dt))) return SampleUse::kRejected;
    const Eigen::Vector3d* accel =
        accel_in != nullptr && in_range(*accel_in, p_.accel_max) ? accel_in : nullptr;
    if (!initialized_ || dt > p_.max_gap) {
      rest_.reset();
      rest_.update(gyro, accel, dt);
      last_gyro_ = gyro;
      if (accel == nullptr) {
        if (initialized_) {  // the acquisition restarts at the next sample with a force
          acquiring_ = true;
          clear_acquisition();
          ++restarts_without_accel;
        }
        return SampleUse::kRejected;
      }
      // begin: the heading (and the attitude) kept, the gyro frame starts at it
      acquiring_ = true;
      clear_acquisition();
      still_time_ = 0.0;
      initialized_ = true;
      accumulate(*accel, 0.0, false);
      return SampleUse::kReacquired;
    }
    const bool at_rest = rest_.update(gyro, accel, dt);
    const bool rest = at_rest && p_.rest_updates;
    int steps = 1;
    if (nominal_dt > 0.0 && dt > 1.5 * nominal_dt) {
      steps = static_cast<int>(std::min(32.0, std::round(dt / nominal_dt)));
    }
    if (acquiring_) {
      q_gyro_ = integrated(q_gyro_, gyro, dt, steps);
      q_ = (up_rotation_ * q_gyro_).normalized();
      last_gyro_ = gyro;
      if (accel == nullptr) return SampleUse::kPropagated;
      const bool quasi = evidence || quasi_static(gyro, *accel);
      still_time_ = quasi ? still_time_ + dt : 0.0;
      accumulate(undelayed(gyro, *accel), dt, still_time_ >= p_.quasi_static_min);
      if (time_all_ >= p_.acquire || at_rest) end_acquisition(at_rest);
      return SampleUse::kUpdated;
    }

    // (1) attitude: one exponential per nominal period, the rate interpolated over drop-outs.
    loop_ran_ = true;
    q_ = integrated(q_, gyro, dt, steps);
    last_gyro_ = gyro;
    const Eigen::Matrix3d r = q_.toRotationMatrix();
    // (2) this sample's dynamics, kept for the interval's product and noise integral
    interval_a_.push_back(error_dynamics(p_.gravity, r));
    interval_dt_.push_back(dt);
    SampleUse use = SampleUse::kPropagated;
    if (accel != nullptr) {
      // the force measured accel_delay earlier, rotated to this sample's instant (first order)
      const Eigen::Vector3d a = undelayed(gyro, *accel);
      const Eigen::Vector2d aw = (r * a).head<2>();
      if (steps == 1 || !have_last_accel_) {
        v_ += aw * dt;
      } else {  // the weights of a linearly interpolated force over the sub-steps
        double wl = 0.0;
        for (int j = 1; j <= steps; ++j) wl += 1.0 - static_cast<double>(j) / steps;
        wl /= steps;  // = (steps − 1) / (2 steps)
        v_ += (wl * last_accel_world_ + (1.0 - wl) * aw) * dt;
      }
      last_accel_world_ = aw;
      have_last_accel_ = true;
      interval_has_accel_ = true;
      use = SampleUse::kUpdated;
    }
    double interval = 0.0;
    for (const double h : interval_dt_) interval += h;
    if (interval >= p_.correction_interval) correct(interval, rest);
    if (!q_.coeffs().allFinite() || !P_.allFinite() || !bias_.allFinite() || !v_.allFinite()) {
      clear();
      return SampleUse::kRejected;
    }
    return use;
  }

  bool initialized() const { return initialized_; }
  /// Whether the first acquisition has ended (before, P_b is zero: nothing is learnt yet).
  bool acquired() const { return acquired_once_; }
  bool corrected() const { return corrected_; }
  /// Whether the last update() ran eqs. (1)-(4) (not rejected, not a step of an acquisition).
  bool loop_ran() const { return loop_ran_; }
  const Eigen::Quaterniond& orientation() const { return q_; }
  const Eigen::Vector3d& gyro_bias() const { return bias_; }
  const Mat7& covariance() const { return P_; }
  Eigen::Matrix3d bias_covariance() const { return P_.block<3, 3>(4, 4); }
  const Eigen::Vector2d& innovation() const { return innovation_; }
  const Eigen::Matrix2d& innovation_covariance() const { return s_; }
  double nis() const { return nis_; }
  bool at_rest() const { return rest_.at_rest(); }
  const Eigen::Matrix4d& steady_state() const { return steady_; }

  // Which paths ran (for the test to check its log exercises them).
  int acquisitions_at_rest = 0, acquisitions_in_motion = 0, acquisitions_still_mean = 0;
  int restarts_without_accel = 0, corrections = 0, multi_sample_corrections = 0;
  int velocity_corrections = 0;  // corrections that applied v̂ = 0
  int capped_tilt_noise = 0;

 private:
  static bool in_range(const Eigen::Vector3d& v, double bound) {
    for (int i = 0; i < 3; ++i) {
      if (!std::isfinite(v(i)) || std::abs(v(i)) > bound) return false;
    }
    return true;
  }
  // The force measured accel_delay earlier, rotated to this sample's instant (first order).
  Eigen::Vector3d undelayed(const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel) const {
    return (Eigen::Matrix3d::Identity() - p_.accel_delay * skew(gyro - bias_)) * accel;
  }
  bool quasi_static(const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel) const {
    return std::abs(accel.norm() - p_.gravity) < p_.quasi_static_accel &&
           (gyro - bias_).norm() < p_.quasi_static_gyro;
  }
  Eigen::Quaterniond integrated(Eigen::Quaterniond q, const Eigen::Vector3d& gyro, double dt,
                                int steps) const {
    const double h = dt / steps;
    for (int j = 1; j <= steps; ++j) {
      const double f = static_cast<double>(j) / steps;
      const Eigen::Vector3d w = (1.0 - f) * last_gyro_ + f * gyro - bias_;
      q = q * exp_rotation(w * h);
    }
    return q.normalized();
  }
  void clear_acquisition() {
    q_gyro_ = q_;
    up_rotation_.setIdentity();
    sum_all_.setZero();
    sum_still_.setZero();
    time_all_ = time_still_ = 0.0;
  }
  void clear_interval() {
    interval_a_.clear();
    interval_dt_.clear();
    interval_has_accel_ = false;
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
    initialized_ = acquiring_ = acquired_once_ = corrected_ = false;
    clear_interval();
    clear_acquisition();
    still_time_ = 0.0;
  }
  // The mean specific force in the gyro frame (of the quasi-static samples once they span
  // quasi_static_min), and the tilt that turns it up.
  void accumulate(const Eigen::Vector3d& accel, double dt, bool still) {
    const Eigen::Vector3d f = q_gyro_ * accel;
    const double w = dt > 0.0 ? dt : 1e-9;
    sum_all_ += w * f;
    time_all_ += dt;
    if (still) {
      sum_still_ += w * f;
      time_still_ += dt;
    }
    up_rotation_ = rotation_onto_up(time_still_ >= p_.quasi_static_min ? sum_still_ : sum_all_);
    q_ = (up_rotation_ * q_gyro_).normalized();
  }
  void end_acquisition(bool at_rest) {
    acquiring_ = false;
    v_.setZero();
    have_last_accel_ = false;
    clear_interval();
    acquisitions_still_mean += time_still_ >= p_.quasi_static_min;
    (at_rest ? acquisitions_at_rest : acquisitions_in_motion) += 1;
    const Eigen::Matrix3d pb = P_.block<3, 3>(4, 4);
    P_.setZero();
    P_.topLeftCorner<4, 4>() = steady_;
    const double sv = at_rest ? 0.0 : p_.velocity_sigma_acquired;
    P_(0, 0) += sv * sv;
    P_(1, 1) += sv * sv;
    if (acquired_once_) {
      P_.block<3, 3>(4, 4) = pb;
    } else if (p_.estimate_bias) {
      P_.block<3, 3>(4, 4) = p_.bias_sigma_init * p_.bias_sigma_init * Eigen::Matrix3d::Identity();
    }
    acquired_once_ = true;
  }
  // The end of a correction interval of T seconds: P ← F P Fᵀ + Q, then eqs. (3), (4).
  void correct(double t, bool rest) {
    ++corrections;
    multi_sample_corrections += interval_a_.size() > 1;
    const std::size_t n = interval_a_.size();
    // after[j] = F_n ⋯ F_{j+1}
    std::vector<Mat7> after(n, Mat7::Identity());
    for (std::size_t j = n - 1; j-- > 0;) {
      after[j] = after[j + 1] * transition_of(interval_a_[j + 1], interval_dt_[j + 1]);
    }
    const Mat7 f = after[0] * transition_of(interval_a_[0], interval_dt_[0]);
    Mat7 qc = Mat7::Zero();
    qc(2, 2) = qc(3, 3) = p_.gyro_noise * p_.gyro_noise;
    Mat7 q_tilt = Mat7::Zero();
    for (std::size_t j = 0; j < n; ++j) {
      const double h = interval_dt_[j];
      auto integrand = [&](double remaining) {
        const Mat7 phi = after[j] * transition_of(interval_a_[j], remaining);
        return Mat7(phi * qc * phi.transpose());
      };
      q_tilt += h / 6.0 * (integrand(0.0) + 4.0 * integrand(0.5 * h) + integrand(h));
    }
    P_ = f * P_ * f.transpose();
    const double tilt_cap = p_.tilt_sigma_max * p_.tilt_sigma_max;
    if (P_(2, 2) < tilt_cap && P_(3, 3) < tilt_cap) {
      P_ += q_tilt;
    } else {
      ++capped_tilt_noise;
    }
    const double bias_cap = p_.bias_sigma_init * p_.bias_sigma_init;
    if (p_.estimate_bias) {
      for (int i = 4; i < 7; ++i) {
        if (P_(i, i) < bias_cap) P_(i, i) += p_.bias_random_walk * p_.bias_random_walk * t;
      }
    }
    if (interval_has_accel_) {
      // (3) z = v̂ with R = r_c/T, or the ZUPT noise at rest
      Eigen::Matrix<double, 2, 7> hv = Eigen::Matrix<double, 2, 7>::Zero();
      hv.leftCols<2>().setIdentity();
      const double noise = (rest ? p_.rest_velocity_noise * p_.rest_velocity_noise : r_c_) / t;
      const Eigen::Matrix2d rv = noise * Eigen::Matrix2d::Identity();
      const Eigen::Vector2d y = v_;
      const Eigen::Matrix2d s = hv * P_ * hv.transpose() + rv;
      innovation_ = y;
      s_ = s;
      nis_ = y.dot(s.ldlt().solve(y));
      joseph<2>(hv, rv, y);
      corrected_ = true;
      ++velocity_corrections;
    }
    if (rest && p_.estimate_bias) {
      // (4) z = ω_lp − b̂ = −δb + n, R = r_b/T
      Eigen::Matrix<double, 3, 7> hb = Eigen::Matrix<double, 3, 7>::Zero();
      hb.rightCols<3>() = -Eigen::Matrix3d::Identity();
      const Eigen::Matrix3d rb =
          (p_.rest_bias_noise * p_.rest_bias_noise / t) * Eigen::Matrix3d::Identity();
      joseph<3>(hb, rb, Eigen::Vector3d(rest_.gyro_lowpass() - bias_));
    }
    clear_interval();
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
  RestDetector rest_;
  double r_c_ = 0.0;
  Eigen::Matrix4d steady_ = Eigen::Matrix4d::Zero();
  Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d bias_ = Eigen::Vector3d::Zero(), last_gyro_ = Eigen::Vector3d::Zero();
  Eigen::Vector2d v_ = Eigen::Vector2d::Zero(), last_accel_world_ = Eigen::Vector2d::Zero();
  bool have_last_accel_ = false;
  Mat7 P_ = Mat7::Zero();
  std::vector<Mat7> interval_a_;
  std::vector<double> interval_dt_;
  bool interval_has_accel_ = false, corrected_ = false, loop_ran_ = false;
  Eigen::Vector2d innovation_ = Eigen::Vector2d::Zero();
  Eigen::Matrix2d s_ = Eigen::Matrix2d::Zero();
  double nis_ = 0.0;
  bool initialized_ = false, acquiring_ = false, acquired_once_ = false;
  // acquisition
  Eigen::Quaterniond q_gyro_ = Eigen::Quaterniond::Identity(),
                     up_rotation_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d sum_all_ = Eigen::Vector3d::Zero(), sum_still_ = Eigen::Vector3d::Zero();
  double time_all_ = 0.0, time_still_ = 0.0, still_time_ = 0.0;
};

}  // namespace fusegraph::attitude_test
