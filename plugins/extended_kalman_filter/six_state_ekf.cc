#include "six_state_ekf.hpp"

#include <cmath>

#include "tilt_steps.hpp"

namespace fusegraph::ekf {

SixStateEkf::SixStateEkf(const SixStateEkfSettings& s) : s_(s) { reset(); }

void SixStateEkf::reset() {
  tilt_ = {};
  phi_dt_ = 0.0;
  mask_ = 0;
  pitch_clamps_ = 0;
  refused_ = 0;
}

bool SixStateEkf::step(const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel, bool accel_ok,
                       const Eigen::Vector2d& tilt_rate, bool tilt_rate_ok, bool gamma_theta,
                       bool gamma_d, double dt, double median_dt, bool long_gap) {
  mask_ = 0;
  if (long_gap) tilt_.lose_tilt();  // seconds without samples: nothing to integrate
  const TiltAcquisition::Phase phase =
      tilt_.acquire(filter_, accel, accel_ok, Eigen::Vector3d::Zero(), s_.initial_eta_std,
                    s_.initial_angle_std, s_.initial_yaw_std);
  if (phase != TiltAcquisition::Phase::kTracking) return phase != TiltAcquisition::Phase::kWaiting;
  if (!(dt > 0.0 && median_dt > 0.0)) return true;  // no time elapsed (first stamp)
  // φ_j = exp(−dt/τ_j), ALGORITHM §6.2 (recommended φ_j), exact for any dt; kept while dt stays
  // within 1e-9 of the dt it was computed for (the stamps of a regular log differ in their last
  // bits; exp(−dt/τ) changes by less than 1e-9·dt/τ then).
  if (std::abs(dt - phi_dt_) > 1e-9 * dt) {
    for (int j = 0; j < 3; ++j) {
      phi_[j] = std::exp(-dt / s_.tau[j]);
      a_[j] = -phi_[j];  // seed AR convention: ε⁺ = −a ε + ξ
    }
    phi_dt_ = dt;
  }
  // Linearisation point θ̄ = the latest a-posteriori estimate (ALGORITHM §1.1).
  const Eigen::Vector3d theta_bar = filter_.state().head<3>();
  SixStateModel& m = filter_.model();
  m.e_bar = rotation::euler_rate_matrix<double>(theta_bar);
  m.a_eta = eta_transition(theta_bar, a_);  // A_ηp = −E D_a E⁻¹ (§6.2)
  // Q' = blockdiag(dt T̄ σ_fl² I, E diag(σ_η² (1 − φ²)) Eᵀ); F_u U F_uᵀ adds dt T̄ E Σ_ω Eᵀ
  // (§6.3; dt T̄ = T² on a regular log).
  m.dt = dt;
  Filter::StateMatrix q_add = Filter::StateMatrix::Zero();
  q_add.topLeftCorner<3, 3>().diagonal().setConstant(dt * median_dt * s_.rate_floor *
                                                     s_.rate_floor);
  const Eigen::Vector3d drive =
      (s_.eta_std * s_.eta_std) * (Eigen::Vector3d::Ones() - phi_.cwiseProduct(phi_));
  q_add.bottomRightCorner<3, 3>() = m.e_bar * drive.asDiagonal() * m.e_bar.transpose();
  const Eigen::Matrix3d u_cov = gyro_input_covariance(s_.gyro_noise, median_dt, dt);
  if (!filter_.predict(gyro, u_cov, q_add)) {
    ++refused_;
    return true;
  }
  if (std::abs(filter_.state()[1]) >= rotation::kMaxPitch) ++pitch_clamps_;

  // Measurement rows, switched (§6.2): rows 1–2 by γ_θ, rows 3–4 by γ_d.
  if (accel_ok && gamma_theta) mask_ |= 0b0011;
  if (tilt_rate_ok && gamma_d) mask_ |= 0b1100;
  if (mask_ == 0) {
    filter_.skip();
    return true;
  }
  m.rate_from_gyro = m.e_bar.topRows<2>() * gyro;  // D_u u = E_12(θ̄) ω
  Eigen::Vector4d y = Eigen::Vector4d::Zero();
  if (mask_ & 0b0011) y.head<2>() = rotation::tilt_from_specific_force<double>(accel);
  if (mask_ & 0b1100) y.tail<2>() = tilt_rate;
  Eigen::Matrix4d r = Eigen::Matrix4d::Zero();
  r.topLeftCorner<2, 2>() =
      tilt_measurement_noise(theta_bar, s_.accel_noise, s_.quasi_static, s_.gravity);
  r.bottomRightCorner<2, 2>().diagonal().setConstant(s_.tilt_rate_noise * s_.tilt_rate_noise);
  if (!filter_.update(y, r, mask_)) ++refused_;
  return true;
}

void SixStateEkf::inflate_tilt(double variance) {
  if (tilt_.initialised()) inflate_tilt_variance(filter_, variance);
}

}  // namespace fusegraph::ekf
