// The seed's general 6-state model (ALGORITHM §6) as an ExtendedKalmanFilter model.
//
// State x = [θ1, θ2, θ3 (rad), η1, η2, η3 (rad/s)], η = Euler-rate error of the gyros (true
// Euler rate = E(θ̄)·ω + η, §6.2 sign convention); input u = ω (rad/s); measurement
// z = [θ_a1, θ_a2, θ̇_a1, θ̇_a2] (accelerometer tilt §1.3 and its rate, e.g. from FOAW §4.2).
// θ̄ = the latest a-posteriori estimate (§1.1), frozen during one step, so that
// Time: T = dt, the sample's own dt from the stamps; T̄ = the recording's median dt.
//   f(x, u) = [θ + T·η + T·E(θ̄)·u ;  A_ηp·η]        ⇒  F_x = Φ = [I  T·I; 0  A_ηp],
//                                                       F_u = Γ_u = [T·E(θ̄); 0]        (§6.2)
//   h(x)    = [θ1, θ2, η1 + (E_12(θ̄)u)_1, η2 + (E_12(θ̄)u)_2]   (H and D_u of §6.2)
//   A_ηp    = −E(θ̄)·D_a·E(θ̄)⁻¹, D_a = diag((a_1x + a_2x)/2, a_1y, a_2y), computed numerically
//             (the seed's printed matrix has a sign error in entry (2,3), §6.2/§10.4);
//             a_j = −exp(−T/τ_j) (AR-polynomial sign convention, §6.2), exact for any dt
//             (computed once for the median dt, per step for other dts).
//   Q_k     = F_u U F_uᵀ + Q' = blockdiag(dt T̄ E Σ_ω Eᵀ + dt T̄ σ_fl² I,  E diag(σ_η²(1 − φ_j²)) Eᵀ)
//             with φ_j = exp(−T/τ_j) (§6.3 with correction (1)); U = σ_ω² (T̄/dt) I: σ_ω, σ_fl
//             per sample at the median rate, as densities σ²·T̄ (the seed's T² on a regular log).
//   R       = blockdiag(J Σ_a Jᵀ + (σ_qs/g)² I,  σ_θ̇² I)  (rows 3–4: simplified, no cross term).
// Rows 1–2 are gated by γ_θ, rows 3–4 by γ_d (row-switched Joseph update, §6.2, §4.1).
// Pitch is held inside |θ2| ≤ 89° (ALGORITHM §9), roll and yaw wrapped, as in orientation_ekf.
// Long gap (the caller says so): not integrated; at the next valid accelerometer sample roll and
// pitch are re-initialised from it with their initial variance (yaw kept, its initial variance;
// η and its covariance kept).
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "fusegraph/math/extended_kalman_filter.hpp"
#include "fusegraph/math/rotation.hpp"
#include "tilt_steps.hpp"

namespace fusegraph::ekf {

/// A_ηp = −E(θ̄)·diag(a)·E(θ̄)⁻¹ (ALGORITHM §6.2), a = [(a_1x + a_2x)/2, a_1y, a_2y].
inline Eigen::Matrix3d eta_transition(const Eigen::Vector3d& theta_bar, const Eigen::Vector3d& a) {
  return -rotation::euler_rate_matrix<double>(theta_bar) * a.asDiagonal() *
         rotation::euler_rate_matrix_inverse<double>(theta_bar);
}

struct SixStateModel {
  static constexpr int kStates = 6, kInputs = 3, kMeasurements = 4;
  double dt = 0.005;
  Eigen::Matrix3d e_bar = Eigen::Matrix3d::Identity();       // E(θ̄)
  Eigen::Matrix3d a_eta = Eigen::Matrix3d::Identity();       // A_ηp(θ̄)
  Eigen::Vector2d rate_from_gyro = Eigen::Vector2d::Zero();  // E_12(θ̄)·u of this step (D_u u)

  template <typename T>
  Eigen::Matrix<T, 6, 1> f(const Eigen::Matrix<T, 6, 1>& x, const Eigen::Matrix<T, 3, 1>& u) const {
    const Eigen::Matrix<T, 3, 3> e = e_bar.cast<T>();
    const Eigen::Matrix<T, 3, 3> a = a_eta.cast<T>();
    Eigen::Matrix<T, 6, 1> out;
    out.template head<3>() = x.template head<3>() + T(dt) * x.template tail<3>() + T(dt) * (e * u);
    out.template tail<3>() = a * x.template tail<3>();
    return out;
  }

  template <typename T>
  Eigen::Matrix<T, 4, 1> h(const Eigen::Matrix<T, 6, 1>& x) const {
    return {x[0], x[1], x[3] + T(rate_from_gyro[0]), x[4] + T(rate_from_gyro[1])};
  }

  Eigen::Vector4d residual(const Eigen::Vector4d& y, const Eigen::Vector4d& hx) const {
    Eigen::Vector4d e = y - hx;
    e[0] = rotation::wrap_angle(e[0]);
    return e;
  }

  void normalize(Eigen::Matrix<double, 6, 1>& x) const {
    x[0] = rotation::wrap_angle(x[0]);
    x[1] = rotation::clamp_pitch(x[1]);
    x[2] = rotation::wrap_angle(x[2]);
  }
};

struct SixStateEkfSettings {
  double gravity = 9.81;                                   // m/s²
  double gyro_noise = 2e-3;                                // σ_ω per sample, rad/s
  double accel_noise = 0.05;                               // σ_a per sample, m/s²
  Eigen::Vector3d tau = Eigen::Vector3d::Constant(100.0);  // gyro error time constants, s
  double eta_std = 0.01;          // σ_η, stationary std of the gyro error, rad/s
  double rate_floor = 0.0;        // σ_fl, rad/s
  double quasi_static = 0.1;      // σ_qs, m/s²
  double tilt_rate_noise = 0.02;  // σ_θ̇ of the tilt-rate measurement, rad/s
  double initial_angle_std = 0.035;
  double initial_yaw_std = 1e-3;
  double initial_eta_std = 0.01;
};

class SixStateEkf {
 public:
  using Filter = ExtendedKalmanFilter<SixStateModel>;
  using RowMask = Filter::RowMask;
  explicit SixStateEkf(const SixStateEkfSettings& s = {});

  /// One sample, `dt` (s) after the previous one (0: no propagation), `median_dt` (s) the
  /// recording's median dt, `long_gap` as in OrientationEkf; `tilt_rate_ok`, `gamma_theta`,
  /// `gamma_d` gate the measurement rows.
  bool step(const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel, bool accel_ok,
            const Eigen::Vector2d& tilt_rate, bool tilt_rate_ok, bool gamma_theta, bool gamma_d,
            double dt, double median_dt, bool long_gap = false);
  void reset();
  /// Adds `variance` (rad²) to the θ1, θ2 variances (as OrientationEkf::inflate_tilt; η kept).
  void inflate_tilt(double variance);

  bool initialised() const { return tilt_.initialised(); }
  Eigen::Vector3d euler() const { return filter_.state().head<3>(); }
  Eigen::Vector3d eta() const { return filter_.state().tail<3>(); }
  Eigen::Quaterniond quaternion() const {
    return rotation::euler_to_quaternion<double>(Eigen::Vector3d(euler()));
  }
  const Filter& filter() const { return filter_; }
  RowMask last_mask() const { return mask_; }
  std::int64_t pitch_clamps() const { return pitch_clamps_; }
  std::int64_t refused() const { return refused_; }
  std::int64_t reacquisitions() const { return tilt_.reacquisitions(); }

 private:
  SixStateEkfSettings s_;
  Filter filter_;
  double phi_dt_ = 0.0;                            // the dt that a_, phi_ are for
  Eigen::Vector3d a_ = Eigen::Vector3d::Zero();    // a_j = −φ_j
  Eigen::Vector3d phi_ = Eigen::Vector3d::Zero();  // φ_j = exp(−T/τ_j)
  TiltAcquisition tilt_;
  RowMask mask_ = 0;
  std::int64_t pitch_clamps_ = 0, refused_ = 0;
};

}  // namespace fusegraph::ekf
