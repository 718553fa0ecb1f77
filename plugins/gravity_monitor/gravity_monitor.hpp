// F1, the fault monitor / gravity filter of the hybrid filter (ALGORITHM §5.3, §5.2).
//
// A scalar Kalman filter on the gravity magnitude g with an acceptance gate:
//   predict  P_g⁻ = P_g + q_g·T                       e = ‖a‖ − ĝ,   S_g = P_g⁻ + R_g
//   test     raw_k = [e² ≤ κ²·S_g]                      R_g = σ_‖a‖² + σ_qs²
//   update   only if raw_k: K = P_g⁻/S_g, ĝ += K·e, P_g = (1 − K)·P_g⁻   (else P_g = P_g⁻)
// QRI (γ_g) = 1 only after N_on consecutive raw accepts (debounce, §5.3); one reject sets it to 0.
// γ_f = 0 exactly on the step where QRI goes 0→1 (§5.2), else 1. Optionally the preceding
// QRI = 0 run must have lasted at least `forget_min_off` samples for γ_f to fire (ALGORITHM §13.5:
// fire forgetting only on a long-enough dynamic spell; 0 = the seed's rule).
//
// Optional tests, ANDed with the norm test (§5.3 [E]):
//  - gyro gate ("low speed"): ‖ω‖ < ω_qs (ALGORITHM §13.3, the guard against false accepts).
//  - vector Mahalanobis test d² = rᵀ S_a⁻¹ r ≤ χ²₃(0.99) = 11.34, r = a − ĝ·û.
//    Deviation from §5.3, stated: §5.3 takes û = u(θ̂⁻) and P_θ from the angle filter F3; as a
//    graph node F1 has no access to F3 without a cycle, so F1 tracks its own gravity direction û
//    (propagated with the gyro, û ← exp(−[ω]×T)·û, corrected by accepted samples with a scalar
//    gain) and its tilt variance p_u (grows by (σ_ω T)² per sample). With isotropic noise
//    S_a = ĝ² p_u (I − ûûᵀ) + (σ_a² + σ_qs²) I, so d² = r∥²/s₀ + r⊥²/(ĝ² p_u + s₀) in closed form.
//    Lock-out guard: after `lockout` samples without an accept while ‖ω‖ < ω_qs, the norm test
//    alone decides (and the next accept re-seeds û). Needs the gyro.
//  - re-acquisition (§5.3): after `reacquire` samples without an accept, P_g += σ_re² once.
// Missing input (non-finite accel): counted, F1 predicts only, raw = 0 (QRI drops).
//
// Invariants: P_g > 0 and finite; û unit; outputs always finite. No allocation in step().
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace fusegraph::hybrid {

struct GravityMonitorConfig {
  double period = 1.0 / 200.0;  // T_m, s
  double gravity = 9.80665;     // initial ĝ, m/s²
  double p0 = 0.1 * 0.1;        // P_g,0, (m/s²)²
  double q_g = 1e-6;            // scale drift, (m/s²)²/s
  double sigma_norm = 0.0147;  // σ_‖a‖ ≈ per-axis accelerometer noise, m/s² (§5.7 at 200 Hz)
  double sigma_qs = 0.1;       // tolerated micro-acceleration, m/s² (the main tuning knob)
  double kappa = 3.0;          // gate, standard deviations
  int debounce = 10;           // N_on, samples (50 ms at 200 Hz)
  int forget_min_off = 0;      // samples of QRI = 0 needed before γ_f fires; 0 = seed
  double gyro_gate = 0.0;      // ω_qs, rad/s; 0 = off
  bool vector_test = false;
  double vector_threshold = 11.34;  // χ²₃(0.99)
  double sigma_gyro = 1.75e-3;      // σ_ω per sample, rad/s (vector test's p_u growth)
  double lockout_omega = 1.5;       // ‖ω‖ below which the lock-out guard counts, rad/s
  int lockout = 2000;               // samples (10 s at 200 Hz)
  int reacquire = 2000;             // samples (10 s at 200 Hz); 0 = off
  double sigma_reacquire = 0.2;     // m/s²
};

struct GravityMonitorOutput {
  bool raw = false;          // this sample passed every test
  bool qri = false;          // debounced quasi-static regime indicator γ_g
  bool gamma_f = true;       // 0 on the QRI 0→1 step (forgetting trigger)
  double g_hat = 0.0;        // ĝ after this step, m/s²
  double innovation = 0.0;   // e = ‖a‖ − ĝ⁻, m/s²
  double s = 0.0;            // S_g, (m/s²)²
  double mahalanobis = 0.0;  // d² of the vector test (0 when off)
};

class GravityMonitor {
 public:
  GravityMonitor() = default;
  explicit GravityMonitor(const GravityMonitorConfig& config) : config_(config) { reset(); }
  void configure(const GravityMonitorConfig& config) {
    config_ = config;
    reset();
  }
  void reset();
  /// One sample. `gyro` may be null (no gyro connected: gyro gate and vector test off).
  const GravityMonitorOutput& step(const Eigen::Vector3d& accel, const Eigen::Vector3d* gyro);

  /// Sets ĝ, σ_‖a‖ and (if > 0) σ_ω from a rest period (§13.1): accelerometer mean norm and
  /// per-axis noise, gyro per-axis noise. Non-finite or non-positive values are ignored.
  void set_rest_statistics(double gravity, double sigma_norm, double sigma_gyro = 0.0);

  const GravityMonitorConfig& config() const { return config_; }
  const GravityMonitorOutput& output() const { return out_; }
  double p_g() const { return p_g_; }
  std::int64_t missing() const { return missing_; }
  std::int64_t reacquisitions() const { return reacquisitions_; }
  std::int64_t lockouts() const { return lockouts_; }

 private:
  bool vector_test(const Eigen::Vector3d& a, const Eigen::Vector3d& gyro, double g_pred);
  void track_direction(const Eigen::Vector3d& a);

  GravityMonitorConfig config_;
  GravityMonitorOutput out_;
  double g_hat_ = 9.80665;
  double p_g_ = 0.01;
  int run_ = 0;      // consecutive raw accepts
  int off_run_ = 0;  // length of the current QRI = 0 run
  int since_accept_ = 0;
  bool reacquired_ = false;
  bool qri_prev_ = false;
  Eigen::Vector3d u_hat_ = Eigen::Vector3d::UnitZ();
  double p_u_ = 1.0;  // rad²
  bool u_seeded_ = false;
  int lockout_count_ = 0;
  std::int64_t missing_ = 0;
  std::int64_t reacquisitions_ = 0;
  std::int64_t lockouts_ = 0;
};

}  // namespace fusegraph::hybrid
