// The steps orientation_ekf and six_state_ekf share: both carry roll, pitch, yaw in the first
// three states and measure the accelerometer tilt in the first two rows.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>

#include "fusegraph/math/rotation.hpp"

namespace fusegraph::ekf {

/// Roll and pitch from the tilt of `accel` (ALGORITHM §1.3, §5.5 initialisation), `yaw` given,
/// states 4–6 and their covariance given; roll and pitch with σ = angle_std, yaw with yaw_std.
template <typename Filter>
void reset_from_tilt(Filter& filter, const Eigen::Vector3d& accel, double yaw,
                     const Eigen::Vector3d& tail, const Eigen::Matrix3d& tail_covariance,
                     double angle_std, double yaw_std) {
  const Eigen::Vector2d tilt = rotation::tilt_from_specific_force<double>(accel);
  typename Filter::StateVector x0;
  x0 << tilt[0], rotation::clamp_pitch(tilt[1]), yaw, tail;
  typename Filter::StateMatrix p0 = Filter::StateMatrix::Zero();
  const double a2 = angle_std * angle_std;
  p0.diagonal().template head<3>() << a2, a2, yaw_std * yaw_std;
  p0.template bottomRightCorner<3, 3>() = tail_covariance;
  filter.reset(x0, p0);
}

/// The gyro input's covariance U = σ_ω² (T̄/dt) I: σ_ω per sample at the median rate T̄ as a
/// density (ALGORITHM §6.3).
inline Eigen::Matrix3d gyro_input_covariance(double gyro_noise, double median_dt, double dt) {
  return Eigen::Matrix3d::Identity() * (gyro_noise * gyro_noise * median_dt / dt);
}

/// The tilt measurement's R = J Σ_a Jᵀ + (σ_qs/g)² I at the predicted attitude θ̄
/// (ALGORITHM §1.3).
inline Eigen::Matrix2d tilt_measurement_noise(const Eigen::Vector3d& theta_bar, double accel_noise,
                                              double quasi_static, double gravity) {
  const Eigen::Matrix<double, 2, 3> j = rotation::tilt_jacobian<double>(theta_bar, gravity);
  Eigen::Matrix2d r = accel_noise * accel_noise * (j * j.transpose());
  const double qs = quasi_static / gravity;
  r.diagonal().array() += qs * qs;
  return r;
}

/// Adds `variance` to roll's and pitch's (a shock: the tilt is less certain).
template <typename Filter>
void inflate_tilt_variance(Filter& filter, double variance) {
  if (!(variance > 0.0) || !std::isfinite(variance)) return;
  typename Filter::StateMatrix p = filter.covariance();
  p(0, 0) += variance;
  p(1, 1) += variance;
  filter.reset(filter.state(), p);
}

/// Roll and pitch acquisition, which both models share (ALGORITHM §5.5 initialisation): the
/// filter starts at the tilt of the first usable accelerometer sample, with states 4–6 at their
/// start values; after a long gap (seconds without samples, nothing to integrate) roll and pitch
/// are taken again from the next usable sample, yaw and states 4–6 kept with their covariance.
/// A sample that (re-)acquires is consumed: no propagation, no update.
class TiltAcquisition {
 public:
  /// What a step does with its sample.
  enum class Phase {
    kWaiting,   // never initialised and no usable accelerometer sample: no estimate yet
    kHolding,   // a re-acquire is due and no usable accelerometer sample: the estimate is held
    kAcquired,  // roll and pitch were (re-)initialised from this sample
    kTracking,  // the filter runs: propagate and update as usual
  };

  bool initialised() const { return initialised_; }
  std::int64_t reacquisitions() const { return reacquisitions_; }
  /// A long gap: the tilt is re-acquired from the next usable sample (no-op before the start).
  void lose_tilt() {
    if (initialised_) pending_ = true;
  }

  /// The phase of this sample; initialises `filter` (roll, pitch σ = angle_std, yaw σ = yaw_std)
  /// when it acquires. `start_tail`, `start_tail_std`: states 4–6 at the start and their σ.
  template <typename Filter>
  Phase acquire(Filter& filter, const Eigen::Vector3d& accel, bool accel_ok,
                const Eigen::Vector3d& start_tail, double start_tail_std, double angle_std,
                double yaw_std) {
    if (initialised_ && !pending_) return Phase::kTracking;
    if (!accel_ok) return initialised_ ? Phase::kHolding : Phase::kWaiting;
    if (initialised_) {
      // Copies: reset_from_tilt overwrites the state and covariance they come from.
      const Eigen::Vector3d tail = filter.state().template tail<3>();
      const Eigen::Matrix3d tail_covariance =
          filter.covariance().template bottomRightCorner<3, 3>();
      reset_from_tilt(filter, accel, filter.state()[2], tail, tail_covariance, angle_std, yaw_std);
      pending_ = false;
      ++reacquisitions_;
    } else {
      reset_from_tilt(filter, accel, 0.0, start_tail,
                      Eigen::Matrix3d::Identity() * start_tail_std * start_tail_std, angle_std,
                      yaw_std);
      initialised_ = true;
    }
    return Phase::kAcquired;
  }

 private:
  bool initialised_ = false, pending_ = false;
  std::int64_t reacquisitions_ = 0;
};

}  // namespace fusegraph::ekf
