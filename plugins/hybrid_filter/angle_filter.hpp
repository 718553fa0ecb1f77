// F3, the angular position filter of the hybrid filter (ALGORITHM §5.5).
//
// State x_θ = [θ1 roll, θ2 pitch] (rad) with covariance P_θ (2×2); yaw θ3 open loop.
// Time: every prediction takes the dt of its own sample (from the stamps, fusegraph::SampleClock)
// and the median dt T̄ of the recording; the seed's T is dt.
//   predict  exact (default, ALGORITHM §13.2): q⁻ = q ⊗ exp(ω_c·dt), θ⁻ = euler(q⁻)
//            euler (the seed, §1.2/§5.5):      θ⁻_12 = θ_12 + dt·E_12(θ̄)·ω_c, θ3 += dt·E_3(θ̄)·ω_c
//            with ω_c = ω − ω_corr the drift-compensated body rate (so E_12·ω_corr = x̂_d, §5.5
//            u_k = T(E_12 ω − x̂_d)).
//            P⁻ = P + dt·T̄·[(E Σ_ω Eᵀ)_12 + P_d + σ_fl² I]                     (§5.5 Q_θ)
//            The seed's T² with T = dt·T̄/T̄: Σ_ω, σ_fl² are per-sample variances at the median
//            rate, so σ²·T̄ is their white-noise density and the growth is linear in the actual
//            dt (a gap of 3 samples grows P by 3 samples' worth). On a regular log dt = T̄ and
//            this is the seed's T² exactly.
//   update   (only when γ_θ = 1) y = tilt(a) (§1.3), innovation e = y − θ⁻ wrapped to (−π, π],
//            R_θ = J Σ_a Jᵀ + (σ_qs/g)² I, Joseph form (§4.1, written out for H = I and 2×2).
//            Exact mode takes e from a and q⁻ directly (fast_math::tilt_minus_roll_pitch: one
//            atan2 per axis, neither angle pair formed) and rotates q by the correction, which
//            changes roll and pitch by exactly δ = K e and keeps the yaw.
// Pitch near ±90° (documented behaviour, tested): exact mode propagates the quaternion with no
// singularity; its Euler output follows rotation::matrix_to_euler (pitch in [−90°, 90°]); E and J
// use the pitch clamped at 89°, so R_θ's roll variance is large there and roll updates are weak.
// Euler mode (the seed) cannot pass ±90°: its pitch state is held within ±89°.
// Invariants: |q| = 1; P_θ SPD; outputs finite (an update that would break this is refused).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "fusegraph/math/fast_math.hpp"
#include "fusegraph/math/kalman.hpp"
#include "fusegraph/math/rotation.hpp"

namespace fusegraph::hybrid {

enum class Propagation { kExact, kEuler };

struct AngleFilterConfig {
  Propagation propagation = Propagation::kExact;
  Eigen::Matrix3d sigma_gyro = Eigen::Matrix3d::Identity() * 1.75e-3 * 1.75e-3;  // Σ_ω, (rad/s)²
  Eigen::Matrix3d sigma_accel = Eigen::Matrix3d::Identity() * 0.0147 * 0.0147;   // Σ_a, (m/s²)²
  double sigma_qs = 0.1;      // tolerated micro-acceleration, m/s²
  double sigma_floor = 0.01;  // residual-drift floor σ_fl, rad/s
  double gravity = 9.80665;   // m/s²
  double p0 =
      (2.0 * std::numbers::pi / 180.0) * (2.0 * std::numbers::pi / 180.0);  // P_θ,0 = p0·I, rad²
};

class AngleFilter {
 public:
  AngleFilter() { reset(); }
  explicit AngleFilter(const AngleFilterConfig& config) : config_(config) { reset(); }
  void configure(const AngleFilterConfig& config) {
    config_ = config;
    reset();
  }
  /// Σ_ω, Σ_a diagonal (the usual case; R_θ and Q_θ then skip the zero terms).
  bool gyro_diagonal() const { return gyro_diagonal_; }
  bool accel_diagonal() const { return accel_diagonal_; }
  /// θ = 0, P = p0·I.
  void reset();
  /// Sets the attitude (roll, pitch, yaw) and P = p0·I.
  void initialize(const Eigen::Vector3d& euler);
  /// Re-acquisition after a long gap: roll and pitch from the accelerometer's specific force f
  /// (finite, non-zero), yaw kept, P = p0·I.
  void reinitialize_tilt(const Eigen::Vector3d& specific_force);

  /// Prediction over `dt` (s) with the compensated body rate ω_c (rad/s); `e` = E(θ̄); `p_d` =
  /// Euler-rate drift covariance (2×2) from F2 (zero when there is no F2); `t2` = dt·T̄ (s², the
  /// seed's T²; T̄ = median dt). dt = t2 = 0 leaves the state and P as they are.
  void predict(const Eigen::Vector3d& omega_c, const Eigen::Matrix3d& e, const Eigen::Matrix2d& p_d,
               double dt, double t2);
  /// Update with the accelerometer's specific force f (m/s², finite, non-zero): y = tilt(f);
  /// `j` = J(θ̄). Returns false if refused.
  bool update(const Eigen::Vector3d& specific_force, const Eigen::Matrix<double, 2, 3>& j);
  /// γ_θ = 0: no update this step.
  void skip();

  /// Roll, pitch, yaw (rad). Exact mode computes them from q on demand (atan2 is the dearest
  /// part of a step, and a pipeline that reads the quaternion never needs them).
  const Eigen::Vector3d& euler() const {
    if (!roll_pitch_known_ || !yaw_known_) resolve_euler();
    return euler_;
  }
  /// sin/cos of roll and (clamped) pitch of the a-posteriori attitude: the linearisation point
  /// θ̄ of the next step (E, E⁻¹, J are built from it without further trigonometry).
  const rotation::RollPitchTrig<double>& trig() const { return trig_; }
  /// 1/trig().c2 (E and J need it; computed with trig() so that they need no division).
  double inv_cos_pitch() const { return inv_c2_; }
  const Eigen::Quaterniond& quaternion() const { return q_; }
  const Eigen::Matrix2d& covariance() const { return p_; }
  const Eigen::Vector2d& innovation() const { return innovation_; }
  const Eigen::Matrix2d& innovation_covariance() const { return s_; }
  double nis() const { return nis_; }
  const Eigen::Matrix2d& gain() const { return gain_; }
  bool updated() const { return updated_; }
  std::int64_t refused() const { return refused_; }
  const AngleFilterConfig& config() const { return config_; }

 private:
  void sync_quaternion();
  void finish_step();
  // The Kalman update of §5.5 for H = I: gain, NIS, Joseph-form P; δ = K e. False if refused.
  // Scalars in and out: these values were just computed as scalars, and a vector load of them
  // would stall on store forwarding (measured: a fifth of the update's time).
  bool correct(double e0, double e1, const Eigen::Matrix2d& r, Eigen::Vector2d* delta);
  bool update_exact(const Eigen::Vector3d& f, const Eigen::Matrix2d& r);
  bool update_euler(const Eigen::Vector3d& f, const Eigen::Matrix2d& r);
  void resolve_euler() const;  // fills the unknown parts of euler_ from q (exact mode)
  // Exact mode: q ← q ⊗ [qx(−θ1) qy(δ2) qx(θ1)] ⊗ qx(δ1), whose ZYX angles are exactly
  // (θ1 + δ1, θ2 + δ2, θ3): the F3 roll/pitch correction without rebuilding q from angles. Also
  // sets trig_ from pred_ and δ by the angle-addition formulas (no square root or division).
  void apply_roll_pitch_correction(const Eigen::Vector2d& delta);
  AngleFilterConfig config_;
  // Exact mode: q is the state; euler_ caches its ZYX angles. After a prediction neither part is
  // known; after an update roll and pitch are (the corrected values), yaw is not.
  mutable Eigen::Vector3d euler_ = Eigen::Vector3d::Zero();
  mutable bool roll_pitch_known_ = true, yaw_known_ = true;
  Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
  rotation::RollPitchTrig<double> trig_{0.0, 1.0, 0.0, 1.0};
  rotation::RollPitchTrig<double> trig_pred_{0.0, 1.0, 0.0, 1.0};  // of θ⁻ (exact mode)
  double inv_c2_ = 1.0, inv_c2_pred_ = 1.0;                        // 1/c2 of trig_, trig_pred_
  // Exact mode, of q⁻: the rotation entries and the unclamped sin/cos of roll and pitch
  // (pred_ok_ = false at gimbal lock, where the update takes the Euler-angle route).
  fast_math::ZyxEntries rows_{1.0, 0.0, 0.0, 0.0, 1.0};
  rotation::RollPitchTrig<double> pred_{0.0, 1.0, 0.0, 1.0};
  bool pred_ok_ = true;
  Eigen::Matrix2d p_ = Eigen::Matrix2d::Identity();
  Eigen::Vector2d innovation_ = Eigen::Vector2d::Zero();
  Eigen::Matrix2d s_ = Eigen::Matrix2d::Zero();
  Eigen::Matrix2d gain_ = Eigen::Matrix2d::Zero();
  double nis_ = 0.0;
  bool updated_ = false;
  bool gyro_diagonal_ = true, accel_diagonal_ = true;
  double qs2_ = 0.0;  // (σ_qs/g)², rad²
  std::int64_t refused_ = 0;
};

}  // namespace fusegraph::hybrid
