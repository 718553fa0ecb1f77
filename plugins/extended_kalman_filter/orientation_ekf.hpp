// Orientation EKF: the seed's "standard" filter with the accelerometer always on (ALGORITHM §1,
// §5.5 with γ_θ = 1, §13 "standard KF"), written as an ExtendedKalmanFilter model.
//
// State x = [θ1 roll, θ2 pitch, θ3 yaw (rad), b1, b2, b3 gyro bias (rad/s)], input u = ω gyro
// (rad/s, body), measurement y = [θ_a1, θ_a2] = tilt(f) of the accelerometer (§1.3).
// Time: T = dt, the sample's own dt from the stamps; T̄ = the recording's median dt.
//   propagation `exact` (default, §1.2/§13.2):  q(θ⁺) = q(θ) ⊗ exp((ω − b)·dt),  b⁺ = b
//   propagation `euler` (the seed's update):    θ⁺ = θ + dt·E(θ)·(ω − b),      b⁺ = b
//   h(x) = [θ1, θ2]
//   Q_k = F_u U F_uᵀ + Q',  U = σ_ω² (T̄/dt) I,  Q' = diag(dt·T̄·σ_fl² I₃, dt σ_b² I₃)
//         (seed EKF slide, §6.3). σ_ω and σ_fl are per sample at the median rate, i.e. the
//         densities σ²·T̄: F_u U F_uᵀ ≈ dt·T̄·E σ_ω² Eᵀ grows linearly with the actual dt, and
//         on a regular log (dt = T̄) this is the seed's T² σ² exactly.
//   R   = J(θ̄) Σ_a J(θ̄)ᵀ + (σ_qs/g)² I,  Σ_a = σ_a² I                         (§1.3, §5.5)
// Initialisation: roll, pitch from the first valid accelerometer sample, yaw 0, bias b0.
// Long gap (the caller says so): not integrated; at the next valid accelerometer sample roll and
// pitch are re-initialised from it with their initial variance (yaw kept with its initial
// variance, the bias and its covariance kept, grown by σ_b²·dt).
// Pitch is held inside |θ2| ≤ 89° (rotation::kMaxPitch, ALGORITHM §9): an Euler-angle state
// cannot pass gimbal lock, so the filter clamps the pitch state there (counted) and stays finite.
// Roll and yaw are wrapped to (−π, π]; the roll innovation is wrapped too.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "fusegraph/math/extended_kalman_filter.hpp"
#include "fusegraph/math/rotation.hpp"
#include "tilt_steps.hpp"

namespace fusegraph::ekf {

struct OrientationModel {
  static constexpr int kStates = 6, kInputs = 3, kMeasurements = 2;
  double dt = 0.005;
  bool exact = true;

  template <typename T>
  Eigen::Matrix<T, 6, 1> f(const Eigen::Matrix<T, 6, 1>& x, const Eigen::Matrix<T, 3, 1>& u) const {
    const rotation::Vec3<T> theta = x.template head<3>();
    const rotation::Vec3<T> rate = u - x.template tail<3>();
    rotation::Vec3<T> next;
    if (exact) {
      const Eigen::Quaternion<T> q = rotation::euler_to_quaternion<T>(theta);
      next = rotation::quaternion_to_euler<T>(rotation::propagate_attitude<T>(q, rate, dt));
    } else {
      next = theta + T(dt) * (rotation::euler_rate_matrix<T>(theta) * rate);
    }
    Eigen::Matrix<T, 6, 1> out;
    out << next, x.template tail<3>();
    return out;
  }

  template <typename T>
  Eigen::Matrix<T, 2, 1> h(const Eigen::Matrix<T, 6, 1>& x) const {
    return x.template head<2>();
  }

  Eigen::Vector2d residual(const Eigen::Vector2d& y, const Eigen::Vector2d& hx) const {
    return {rotation::wrap_angle(y[0] - hx[0]), y[1] - hx[1]};
  }

  void normalize(Eigen::Matrix<double, 6, 1>& x) const {
    x[0] = rotation::wrap_angle(x[0]);
    x[1] = rotation::clamp_pitch(x[1]);
    x[2] = rotation::wrap_angle(x[2]);
  }
};

struct OrientationEkfSettings {
  bool exact_propagation = true;
  double gravity = 9.81;             // g, m/s²
  double gyro_noise = 2e-3;          // σ_ω per sample, rad/s
  double accel_noise = 0.05;         // σ_a per sample, m/s²
  double bias_random_walk = 1e-4;    // σ_b, rad/s/√s
  double rate_floor = 0.0;           // σ_fl, rad/s (extra angle diffusion)
  double quasi_static = 0.1;         // σ_qs, m/s² (tolerated residual acceleration)
  double initial_angle_std = 0.035;  // rad (≈ 2°) for roll, pitch
  double initial_yaw_std = 1e-3;     // rad
  double initial_bias_std = 0.01;    // rad/s
  Eigen::Vector3d initial_bias = Eigen::Vector3d::Zero();
};

class OrientationEkf {
 public:
  using Filter = ExtendedKalmanFilter<OrientationModel>;
  explicit OrientationEkf(const OrientationEkfSettings& s = {});

  /// One sample, `dt` (s) after the previous one (0: no propagation), `median_dt` (s) the
  /// recording's median dt; `long_gap`: dt is a long gap (re-acquire, see above). `gyro` must be
  /// finite. `accel` is used when `accel_ok` (finite, non-zero). Before the first usable
  /// accelerometer sample the filter is not initialised (returns false).
  bool step(const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel, bool accel_ok, double dt,
            double median_dt, bool long_gap = false);
  void reset();
  /// Adds `variance` (rad²) to the roll and pitch variances: a detected fault left an unmodelled
  /// rotation of up to √variance in the attitude (ExtendedKalmanFilterNode, ALGORITHM §13.5).
  /// The bias block is left alone. No-op before the initialisation or for variance ≤ 0.
  void inflate_tilt(double variance);

  bool initialised() const { return tilt_.initialised(); }
  Eigen::Vector3d euler() const { return filter_.state().head<3>(); }
  Eigen::Vector3d bias() const { return filter_.state().tail<3>(); }
  Eigen::Quaterniond quaternion() const {
    return rotation::euler_to_quaternion<double>(Eigen::Vector3d(euler()));
  }
  const Filter& filter() const { return filter_; }
  /// True if the last step updated with the accelerometer.
  bool updated() const { return updated_; }
  std::int64_t pitch_clamps() const { return pitch_clamps_; }
  std::int64_t refused() const { return refused_; }
  std::int64_t reacquisitions() const { return tilt_.reacquisitions(); }

 private:
  OrientationEkfSettings s_;
  Filter filter_;
  TiltAcquisition tilt_;
  bool updated_ = false;
  std::int64_t pitch_clamps_ = 0, refused_ = 0;
};

}  // namespace fusegraph::ekf
