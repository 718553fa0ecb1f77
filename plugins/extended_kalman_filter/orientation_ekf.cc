#include "orientation_ekf.hpp"

#include <cmath>

#include "tilt_steps.hpp"

namespace fusegraph::ekf {

OrientationEkf::OrientationEkf(const OrientationEkfSettings& s) : s_(s) {
  filter_.model().exact = s.exact_propagation;
  reset();
}

void OrientationEkf::reset() {
  tilt_ = {};
  updated_ = false;
  pitch_clamps_ = 0;
  refused_ = 0;
}

bool OrientationEkf::step(const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel, bool accel_ok,
                          double dt, double median_dt, bool long_gap) {
  updated_ = false;
  if (long_gap && tilt_.initialised()) {
    // Seconds without samples: nothing to integrate, the bias walked for dt; re-acquire the tilt.
    Filter::StateMatrix p = filter_.covariance();
    p.bottomRightCorner<3, 3>().diagonal().array() +=
        dt * s_.bias_random_walk * s_.bias_random_walk;
    filter_.reset(filter_.state(), p);
    tilt_.lose_tilt();
  }
  const TiltAcquisition::Phase phase =
      tilt_.acquire(filter_, accel, accel_ok, s_.initial_bias, s_.initial_bias_std,
                    s_.initial_angle_std, s_.initial_yaw_std);
  if (phase != TiltAcquisition::Phase::kTracking) return phase != TiltAcquisition::Phase::kWaiting;
  if (!(dt > 0.0 && median_dt > 0.0)) return true;  // no time elapsed (first stamp)
  // Propagation with the gyro over dt (x⁻ = f(x, ω), P⁻ = F_x P F_xᵀ + F_u U F_uᵀ + Q'), the
  // per-sample noise as a density (see the header): U = σ_ω² T̄/dt, Q' = (dt T̄ σ_fl², dt σ_b²).
  filter_.model().dt = dt;
  const Eigen::Matrix3d input_cov = gyro_input_covariance(s_.gyro_noise, median_dt, dt);
  Filter::StateMatrix additive = Filter::StateMatrix::Zero();  // Q'  (ALGORITHM §6.3)
  additive.topLeftCorner<3, 3>().diagonal().setConstant(dt * median_dt * s_.rate_floor *
                                                        s_.rate_floor);
  additive.bottomRightCorner<3, 3>().diagonal().setConstant(dt * s_.bias_random_walk *
                                                            s_.bias_random_walk);
  if (!filter_.predict(gyro, input_cov, additive)) {
    ++refused_;
    return true;
  }
  if (std::abs(filter_.state()[1]) >= rotation::kMaxPitch) ++pitch_clamps_;
  if (!accel_ok) {
    filter_.skip();
    return true;
  }
  // Tilt measurement with R = J Σ_a Jᵀ + (σ_qs/g)² I at the predicted attitude (ALGORITHM §1.3).
  const Eigen::Vector2d y = rotation::tilt_from_specific_force<double>(accel);
  const Eigen::Vector3d theta_bar = filter_.state().head<3>();
  const Eigen::Matrix2d r =
      tilt_measurement_noise(theta_bar, s_.accel_noise, s_.quasi_static, s_.gravity);
  updated_ = filter_.update(y, r);
  if (!updated_) ++refused_;
  return true;
}

void OrientationEkf::inflate_tilt(double variance) {
  if (tilt_.initialised()) inflate_tilt_variance(filter_, variance);
}

}  // namespace fusegraph::ekf
