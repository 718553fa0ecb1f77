// The hybrid switched orientation filter (ALGORITHM §5.1, §5.2, §5.6): owns F2 (DriftFilter),
// F3 (AngleFilter), the window-consistent drift measurement buffer and the γ logic. F1 (the
// gravity monitor) and, optionally, the adaptive window (FOAW) run outside and deliver QRI, γ_f
// and (n, θ̇_aw, γ_aew); without an external window the estimator runs its own FOAW on the tilt.
//
// One step (§5.6, in this order):
//   θ̄ = last a-posteriori attitude; E(θ̄), E⁻¹, J(θ̄) (from F3's sin/cos of θ̄ and 1/cos θ2);
//   with a window (external or internal): θ_a = tilt(a); r = E·ω;
//   φ_g += T·(r_12,k + r_12,k−1)/2 (trapezoidal: see push_window_sample)
//   QRI = 0 or no window: clear the buffers (no window spans a dynamic phase, §4.2 "Buffer rule");
//   QRI = 1: push e = φ_g − θ_a (and θ_a for the internal FOAW)
//   γ_aew = n ≥ n_min ∧ ‖θ̇_aw‖∞ ≤ ω_max;  γ_d = QRI·γ_aew;  γ_θ = QRI          (§5.2)
//   F2: predict with (1 − γ_f)·Q_F; if γ_d: y_d = slope_n(e) (window-consistent, default) or
//       E_12 ω − θ̇_aw (seed), R_d = κ_R [c_fit(n) J Σ_a Jᵀ + c_g(n) (E Σ_ω Eᵀ)_12]     (§5.4)
//   F3: predict with ω_c = ω − ω_corr (E_12 ω_corr = x̂_d); update with θ_a if γ_θ      (§5.5)
// Standard mode (baseline B2 of §8.1): γ_θ ≡ 1 whenever the accelerometer is valid, no F2.
//
// Initialisation from rest (`init_rest` samples, ALGORITHM §13.1): the first samples are
// assumed static; their statistics set Σ_a, Σ_ω (diagonal), the initial gyro bias (F2), the
// initial tilt (F3), g, and the FOAW band d = 5·σ_θ. Until then the output is the tilt of the
// running accelerometer mean (yaw 0) and the filters do not run. Noise defaults otherwise come
// from the configuration and must be set from the data (§13.1: BROAD is 2.5–3× §5.7).
//
// Bad input: a non-finite gyro sample → the step is skipped (state held), counted; a non-finite
// accelerometer sample → treated as QRI = 0 for this step (no updates), counted. Outputs are
// always finite. No allocation in step() (buffers are sized by configure()).
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "angle_filter.hpp"
#include "drift_filter.hpp"
#include "fusegraph/math/foaw.hpp"
#include "fusegraph/math/rest_statistics.hpp"

namespace fusegraph::hybrid {

enum class HybridMode { kHybrid, kStandard };
enum class DriftMeasurement { kWindow, kSeed };

struct HybridConfig {
  HybridMode mode = HybridMode::kHybrid;
  double period = 1.0 / 200.0;  // T, s (copied into angle/drift configs by configure())
  AngleFilterConfig angle;
  DriftFilterConfig drift;
  DriftMeasurement drift_measurement = DriftMeasurement::kWindow;
  FoawFit fit = FoawFit::kBest;
  int window_cap = 100;         // N, samples (buffer capacity N + 1)
  double band = 0.0;            // d, rad; 0 = 5·σ_θ from Σ_a (ALGORITHM §4.2)
  int n_min = 25;               // samples
  double omega_max = 1.0;       // rad/s
  double kappa_r = 2.0;         // κ_R, window-overlap inflation of R_d
  bool internal_window = true;  // run FOAW here when no external window is given
  int init_rest = 0;            // samples of start-up rest used for initialisation; 0 = off
  bool publish_euler = true;    // false: HybridOutput::euler is not filled (saves three atan2)
};

struct HybridInput {
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   // rad/s, body
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();  // m/s², specific force
  bool qri = false;
  bool gamma_f = true;
  bool window_given = false;  // (window, rate, gamma_aew) come from an adaptive_window node
  int window = 0;
  Eigen::Vector2d rate = Eigen::Vector2d::Zero();  // θ̇_aw, rad/s
  bool gamma_aew = false;
};

struct HybridOutput {
  Eigen::Vector3d euler = Eigen::Vector3d::Zero();             // roll, pitch, yaw, rad (†)
  Eigen::Vector4d quaternion = Eigen::Vector4d(1, 0, 0, 0);    // w, x, y, z; sensor→world
  Eigen::Vector2d drift = Eigen::Vector2d::Zero();             // x̂_d, Euler-rate drift, rad/s
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();         // ω_corr, body, rad/s
  Eigen::Matrix2d p_theta = Eigen::Matrix2d::Zero();           // rad²
  Eigen::Matrix2d p_drift = Eigen::Matrix2d::Zero();           // (rad/s)²
  Eigen::Vector2d innovation = Eigen::Vector2d::Zero();        // F3, rad
  Eigen::Matrix2d s = Eigen::Matrix2d::Zero();                 // F3 S, rad²
  double nis = 0.0;                                            // F3
  Eigen::Vector2d drift_innovation = Eigen::Vector2d::Zero();  // F2, rad/s
  double drift_nis = 0.0;
  bool gamma_theta = false, gamma_d = false, gamma_f = true, gamma_aew = false;
  int window = 0;
  bool initializing = false;
};
// (†) Only with HybridConfig::publish_euler; angle_filter().euler() always has them.

class HybridOrientationEstimator {
 public:
  HybridOrientationEstimator() { configure(HybridConfig{}); }
  explicit HybridOrientationEstimator(const HybridConfig& config) { configure(config); }
  /// Copies the period into the sub-filters, sizes the buffers (allocates), resets.
  void configure(const HybridConfig& config);
  void reset();
  /// Sets the attitude (and F2's initial bias) directly, ending any rest initialisation.
  void initialize(const Eigen::Vector3d& euler, const Eigen::Vector3d& gyro_bias);

  const HybridOutput& step(const HybridInput& in);

  const HybridConfig& config() const { return config_; }
  const HybridOutput& output() const { return out_; }
  const AngleFilter& angle_filter() const { return angle_; }
  const DriftFilter& drift_filter() const { return drift_; }
  /// The FOAW band d per tilt axis (rad).
  const Eigen::Vector2d& band() const { return band_; }
  std::int64_t missing_gyro() const { return missing_gyro_; }
  std::int64_t missing_accel() const { return missing_accel_; }
  std::int64_t window_mismatch() const { return window_mismatch_; }

 private:
  void finish_rest_initialisation();
  void publish();
  void push_window_sample(const Eigen::Vector2d& tilt, const Eigen::Vector2d& r12);
  Eigen::Matrix2d drift_measurement_covariance(int n, const Eigen::Matrix<double, 2, 3>& j,
                                               const Eigen::Matrix3d& e) const;

  HybridConfig config_;
  AngleFilter angle_;
  DriftFilter drift_;
  FoawRing<2> e_ring_;     // e = φ_g − θ_a over the current QRI = 1 run (§5.4)
  FoawRing<2> tilt_ring_;  // θ_a for the internal FOAW (§4.2)
  Eigen::Vector2d phi_g_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d last_tilt_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d last_r12_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d band_ = Eigen::Vector2d::Constant(7.5e-3);
  RestStatistics<3> rest_accel_, rest_gyro_;
  bool initializing_ = false;
  HybridOutput out_;
  std::int64_t missing_gyro_ = 0;
  std::int64_t missing_accel_ = 0;
  std::int64_t window_mismatch_ = 0;
};

}  // namespace fusegraph::hybrid
