// A second implementation of the hybrid estimator (ALGORITHM §5.4–§5.6) for
// hybrid_reference_test.cc, written the plain way (the test file says how) and the time handling
// with it: PlainClock's dt and T̄, and ReferenceHybrid, one step after the other.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <deque>
#include <numbers>
#include <vector>

#include "fusegraph/math/foaw.hpp"
#include "fusegraph/math/kalman.hpp"
#include "fusegraph/math/rotation.hpp"
#include "hybrid_orientation_estimator.hpp"

namespace fusegraph::hybrid::reference_test {

namespace rot = fusegraph::rotation;

// dt and the median dt T̄, written plainly: the median of the last 31 dts not above 1.5 T̄ (all
// of them before T̄ exists), each rounded to 28 significant bits.
class PlainClock {
 public:
  void tick(double t) {
    dt_ = started_ ? t - last_ : 0.0;
    last_ = t;
    if (!started_) {
      started_ = true;
      return;
    }
    if (!window_.empty() && dt_ > 1.5 * median()) return;  // a gap: not in the median
    int e = 0;
    const double m = std::frexp(dt_, &e);
    window_.push_back(std::ldexp(std::floor(std::ldexp(m, 28) + 0.5), e - 28));
    if (window_.size() > 31) window_.pop_front();
  }
  double dt() const { return dt_; }
  double median() const {
    if (window_.empty()) return 0.0;
    std::vector<double> v(window_.begin(), window_.end());
    std::nth_element(v.begin(), v.begin() + (v.size() - 1) / 2, v.end());
    return v[(v.size() - 1) / 2];
  }

 private:
  bool started_ = false;
  double last_ = 0.0, dt_ = 0.0;
  std::deque<double> window_;
};

struct ReferenceOutput {
  Eigen::Quaterniond q;
  Eigen::Vector3d euler;
  Eigen::Matrix2d p_theta, p_drift;
  Eigen::Vector2d drift = Eigen::Vector2d::Zero();
  double nis = 0.0;
  bool gamma_d = false, gamma_theta = false;
};

// ALGORITHM §5.6, one step after the other, with no shortcut.
class ReferenceHybrid {
 public:
  ReferenceHybrid(const HybridConfig& c, const Eigen::Vector3d& euler, const Eigen::Vector3d& bias)
      : c_(c) {
    q_ = rot::euler_to_quaternion<double>(euler);
    euler_ = euler;
    seed_euler_ = c_.angle.propagation == Propagation::kEuler;
    p_ = c_.angle.p0 * Eigen::Matrix2d::Identity();
    body_ = c_.drift.state == DriftState::kBodyBias;
    pd_ = c_.drift.p0 * Eigen::Matrix3d::Identity();
    if (body_) {
      xd_ = bias;
    } else {
      pd_(2, 2) = 0.0;
      xd_.head<2>() = rot::euler_rate_matrix<double>(euler).topRows<2>() * bias;
    }
  }

  // One sample `dt` after the previous one; `tbar` = the median dt.
  ReferenceOutput step(const HybridInput& in, double dt, double tbar) {
    const bool standard = c_.mode == HybridMode::kStandard;
    const double t = dt, g = c_.angle.gravity;
    tbar_ = tbar;
    const Eigen::Vector3d theta_bar = seed_euler_ ? euler_ : rot::quaternion_to_euler<double>(q_);
    const Eigen::Matrix3d e = rot::euler_rate_matrix<double>(theta_bar);
    const Eigen::Matrix<double, 2, 3> e12 = e.topRows<2>();
    const Eigen::Matrix<double, 2, 3> j = rot::tilt_jacobian<double>(theta_bar, g);
    const bool qri = in.qri;
    ReferenceOutput out;
    Eigen::Vector3d omega_corr = Eigen::Vector3d::Zero();
    Eigen::Matrix2d p_d = Eigen::Matrix2d::Zero();
    if (!standard) {
      push_window_sample(in, e12, qri, dt);
      // F2 prediction with the seed forgetting (§5.4 [S]) bounded by p_max (§13.5).
      const int dim = body_ ? 3 : 2;
      for (int i = 0; i < dim; ++i) {
        double add = c_.drift.q_d * t;
        if (!in.gamma_f) {
          const double forget = c_.drift.sigma_f * c_.drift.sigma_f;
          add += std::min(forget, std::max(0.0, c_.drift.p_max - pd_(i, i) - c_.drift.q_d * t));
        }
        pd_(i, i) += add;
      }
      const int n = in.window;
      const int run = static_cast<int>(e_.size());
      out.gamma_d = qri && in.window_given && in.gamma_aew && n >= 1 && n < run;
      if (out.gamma_d) {
        // y_d: the seed's E_12 ω − θ̇_aw (c_g = 1), or the least-squares slope of the last
        // n + 1 values of e = φ_g − θ_a (c_g = 1.2/n); R_d of §5.4.
        const bool seed = c_.drift_measurement == DriftMeasurement::kSeed;
        const Eigen::Vector2d y = seed ? Eigen::Vector2d(e12 * in.gyro - in.rate) : slope(n);
        // Over the window's stamps: var(LS slope)/σ² = 1/Σ(t − t̄)², c_g = 1.2·T̄/span; with
        // uniform spacing the closed forms of §4.2 in T̄.
        double c_fit, c_g;
        if (uniform(n)) {
          c_fit = foaw_slope_variance_factor(c_.fit, n, tbar);
          c_g = 1.2 / n;
        } else {
          double mean = 0.0, sxx = 0.0;
          for (int i = 0; i <= n; ++i) mean += stamp(i) / (n + 1);
          for (int i = 0; i <= n; ++i) sxx += (stamp(i) - mean) * (stamp(i) - mean);
          c_fit = 1.0 / sxx;
          c_g = 1.2 * tbar / (stamp(0) - stamp(n));
        }
        if (seed) c_g = 1.0;
        const Eigen::Matrix3d& sa = c_.angle.sigma_accel;
        const Eigen::Matrix3d& sw = c_.angle.sigma_gyro;
        const Eigen::Matrix2d r =
            c_.kappa_r * (c_fit * j * sa * j.transpose() + c_g * e12 * sw * e12.transpose());
        if (body_) {
          kalman::KalmanWorkspace<3, 2> ws;
          EXPECT_TRUE(ws.update(xd_, pd_, y, e12, r));
        } else {
          kalman::KalmanWorkspace<2, 2> ws;
          Eigen::Vector2d x = xd_.head<2>();
          Eigen::Matrix2d p = pd_.topLeftCorner<2, 2>();
          EXPECT_TRUE(ws.update(x, p, y, Eigen::Matrix2d::Identity(), r));
          xd_.head<2>() = x;
          pd_.topLeftCorner<2, 2>() = p;
        }
      }
      // ω_corr with E_12 ω_corr = x̂_d and no yaw part (§5.5).
      if (body_) {
        omega_corr = xd_;
        p_d = e12 * pd_ * e12.transpose();
      } else {
        const Eigen::Matrix3d e_inv = rot::euler_rate_matrix_inverse<double>(theta_bar);
        omega_corr = e_inv.leftCols<2>() * xd_.head<2>();
        p_d = pd_.topLeftCorner<2, 2>();
      }
      out.drift = body_ ? Eigen::Vector2d(e12 * xd_) : Eigen::Vector2d(xd_.head<2>());
    }
    // F3 (§5.5, exact propagation §13.2). A step off the median dt integrates the trapezoid plus
    // the seed's T̄/2 lead: ω̄ = (ω⁻ + ω)/2 + T̄/(2 dt)·(ω − ω⁻); the sample's own rate otherwise.
    Eigen::Vector3d rate = in.gyro;
    if (dt > 0.0 && std::abs(dt - tbar) > 1e-6 * tbar) {
      rate = 0.5 * (last_gyro_ + in.gyro) + tbar / (2.0 * dt) * (in.gyro - last_gyro_);
    }
    last_gyro_ = in.gyro;
    const Eigen::Vector3d omega_c = rate - omega_corr;
    Eigen::Vector3d theta;
    if (seed_euler_) {  // the seed's θ⁺ = θ + T E(θ̄) ω_c, pitch held within ±89° (§1.2)
      theta = euler_ + t * e * omega_c;
      theta(0) = rot::wrap_angle(theta(0));
      theta(1) = std::clamp(theta(1), -rot::kMaxPitch, rot::kMaxPitch);
      theta(2) = rot::wrap_angle(theta(2));
      q_ = rot::euler_to_quaternion<double>(theta);
    } else {
      q_ = rot::propagate_attitude<double>(q_, omega_c, t);
      theta = rot::quaternion_to_euler<double>(q_);
    }
    Eigen::Matrix2d q_theta = (e * c_.angle.sigma_gyro * e.transpose()).topLeftCorner<2, 2>() + p_d;
    q_theta.diagonal().array() += c_.angle.sigma_floor * c_.angle.sigma_floor;
    p_ += dt * tbar * q_theta;
    out.gamma_theta = standard ? true : qri;
    if (out.gamma_theta) {
      const Eigen::Vector2d y = rot::tilt_from_specific_force<double>(in.accel);
      kalman::KalmanWorkspace<2, 2> ws;
      ws.innovation() << rot::wrap_angle(y(0) - theta(0)), y(1) - theta(1);
      const double qs = c_.angle.sigma_qs / g;
      Eigen::Matrix2d r = j * c_.angle.sigma_accel * j.transpose();
      r.diagonal().array() += qs * qs;
      Eigen::Vector2d x = theta.head<2>();
      EXPECT_TRUE(ws.update_with_innovation(x, p_, Eigen::Matrix2d::Identity(), r));
      out.nis = ws.nis();
      theta(0) = rot::wrap_angle(x(0));
      const double pitch_limit = seed_euler_ ? rot::kMaxPitch : std::numbers::pi / 2;
      theta(1) = std::clamp(x(1), -pitch_limit, pitch_limit);
      q_ = rot::euler_to_quaternion<double>(theta);  // same yaw, corrected roll and pitch
    }
    euler_ = theta;
    out.q = q_;
    out.euler = theta;
    out.p_theta = p_;
    out.p_drift = p_d;
    return out;
  }

 private:
  // φ_g (trapezoidal, §5.4) and the buffer of e = φ_g − θ_a over the current QRI = 1 run, newest
  // last, at most N + 1 values (§4.2 buffer rule).
  void push_window_sample(const HybridInput& in, const Eigen::Matrix<double, 2, 3>& e12, bool qri,
                          double dt) {
    const Eigen::Vector2d r12 = e12 * in.gyro;
    if (!qri) {
      e_.clear();
      t_.clear();
      even_.clear();
      return;
    }
    Eigen::Vector2d tilt = rot::tilt_from_specific_force<double>(in.accel);
    if (e_.empty()) {
      phi_ = tilt;
    } else {
      phi_ += 0.5 * dt * (r12 + last_r12_);
      tilt(0) = last_tilt_(0) + rot::wrap_angle(tilt(0) - last_tilt_(0));
    }
    last_r12_ = r12;
    last_tilt_ = tilt;
    e_.push_back(phi_ - tilt);
    t_.push_back(in.stamp);
    even_.push_back(std::abs(dt - tbar_) <= 1e-6 * tbar_);  // the dt to the previous entry
    if (e_.size() > kCapacity) {
      e_.erase(e_.begin());
      t_.erase(t_.begin());
      even_.erase(even_.begin());
    }
  }
  double stamp(int i) const { return t_[t_.size() - 1 - i]; }
  // Every dt among the newest n + 1 entries is T̄ (to 1e-6).
  bool uniform(int n) const {
    for (int i = 0; i < n; ++i) {
      if (!even_[even_.size() - 1 - i]) return false;
    }
    return true;
  }
  // Least-squares slope of the newest n + 1 values of e against time: −i·T̄ for the i-th newest
  // when the window is uniform, the true stamps otherwise.
  Eigen::Vector2d slope(int n) const {
    Eigen::MatrixXd a(n + 1, 2);
    Eigen::MatrixXd y(n + 1, 2);
    const bool even = uniform(n);
    for (int i = 0; i <= n; ++i) {
      a.row(i) << 1.0, even ? -i * tbar_ : stamp(i) - stamp(0);
      y.row(i) = e_[e_.size() - 1 - i].transpose();
    }
    const Eigen::MatrixXd beta = a.colPivHouseholderQr().solve(y);
    return beta.row(1).transpose();
  }

  HybridConfig c_;
  Eigen::Quaterniond q_;
  Eigen::Matrix2d p_;
  Eigen::Vector3d xd_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d pd_;
  Eigen::Vector3d euler_;  // the state in the seed's Euler-angle propagation
  bool seed_euler_ = false;
  bool body_ = false;
  static constexpr std::size_t kCapacity = 501;  // the estimator's buffer: 0.5 s at 1 kHz
  std::vector<Eigen::Vector2d> e_;
  std::vector<double> t_;
  std::vector<bool> even_;
  double tbar_ = 0.0;
  Eigen::Vector2d phi_ = Eigen::Vector2d::Zero(), last_r12_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d last_tilt_ = Eigen::Vector2d::Zero();
  Eigen::Vector3d last_gyro_ = Eigen::Vector3d::Zero();
};

}  // namespace fusegraph::hybrid::reference_test
