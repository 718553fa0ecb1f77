#include "orientation_ekf.hpp"

namespace fusegraph::ekf {

OrientationEkf::OrientationEkf(const OrientationEkfSettings& s) : s_(s) {
  filter_.model().dt = s.sample_time;
  filter_.model().exact = s.exact_propagation;
  input_cov_ = Eigen::Matrix3d::Identity() * s.gyro_noise * s.gyro_noise;  // U
  additive_.setZero();                                                     // Q'  (ALGORITHM §6.3)
  additive_.topLeftCorner<3, 3>().diagonal().setConstant(s.sample_time * s.sample_time *
                                                         s.rate_floor * s.rate_floor);
  additive_.bottomRightCorner<3, 3>().diagonal().setConstant(s.sample_time * s.bias_random_walk *
                                                             s.bias_random_walk);
  reset();
}

void OrientationEkf::reset() {
  initialised_ = false;
  updated_ = false;
  pitch_clamps_ = 0;
  refused_ = 0;
}

bool OrientationEkf::step(const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel,
                          bool accel_ok) {
  updated_ = false;
  if (!initialised_) {
    if (!accel_ok) return false;
    // Roll and pitch from the tilt, yaw 0 (ALGORITHM §1.3, §5.5 initialisation).
    const Eigen::Vector2d tilt = rotation::tilt_from_specific_force<double>(accel);
    Filter::StateVector x0;
    x0 << tilt[0], rotation::clamp_pitch(tilt[1]), 0.0, s_.initial_bias;
    Filter::StateMatrix p0 = Filter::StateMatrix::Zero();
    p0.diagonal() << s_.initial_angle_std * s_.initial_angle_std,
        s_.initial_angle_std * s_.initial_angle_std, s_.initial_yaw_std * s_.initial_yaw_std,
        Eigen::Vector3d::Constant(s_.initial_bias_std * s_.initial_bias_std);
    filter_.reset(x0, p0);
    initialised_ = true;
    return true;
  }
  // Propagation with the gyro (x⁻ = f(x, ω), P⁻ = F_x P F_xᵀ + F_u U F_uᵀ + Q').
  if (!filter_.predict(gyro, input_cov_, additive_)) {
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
  const Eigen::Matrix<double, 2, 3> j = rotation::tilt_jacobian<double>(theta_bar, s_.gravity);
  Eigen::Matrix2d r = s_.accel_noise * s_.accel_noise * (j * j.transpose());
  const double qs = s_.quasi_static / s_.gravity;
  r.diagonal().array() += qs * qs;
  updated_ = filter_.update(y, r);
  if (!updated_) ++refused_;
  return true;
}

}  // namespace fusegraph::ekf
