// F1, the fault monitor / gravity filter of the hybrid filter (ALGORITHM §5.3, §5.2).
//
// A scalar Kalman filter on the gravity magnitude g with an acceptance gate:
//   predict  P_g⁻ = P_g + q_g·dt                      e = ‖a‖ − ĝ,   S_g = P_g⁻ + R_g
//   test     raw_k = [e² ≤ κ²·S_g]                      R_g = σ_‖a‖² + σ_qs²
//   update   only if raw_k: K = P_g⁻/S_g, ĝ += K·e, P_g = (1 − K)·P_g⁻   (else P_g = P_g⁻)
// Time: step() takes the sample's own dt (s, from the stamps) and the median dt T̄; every
// duration is a time, counted by summing the dts of the samples it spans (each sample stands for
// its dt; a comparison "covers d" is made to half a sample, d − T̄/2, so that on a regular log
// a duration d is exactly lround(d / T̄) samples, the seed's N_on = 50 ms · f_s):
// QRI (γ_g) = 1 only once the current run of raw accepts covers `debounce_s` (debounce, §5.3);
// one reject sets it to 0. γ_f = 0 exactly on the step where QRI goes 0→1 (§5.2), else 1.
// Optionally the preceding QRI = 0 run must have lasted at least `forget_min_off_s` for γ_f to
// fire (ALGORITHM §13.5: fire forgetting only on a long-enough dynamic spell; 0 = the seed's rule).
// A long gap (the caller's SampleClock says kLongGap) ends the accept run and unseeds û: the
// samples after it must re-earn QRI = 1 from scratch (re-acquisition); P_g grows by q_g·dt.
//
// Optional tests, ANDed with the norm test (§5.3 [E]):
//  - gyro gate ("low speed"): ‖ω‖ < ω_qs (ALGORITHM §13.3, the guard against false accepts).
//    Off when no gyro is connected (gyro == nullptr); a connected gyro's NaN sample fails it.
//  - vector Mahalanobis test d² = rᵀ S_a⁻¹ r ≤ χ²₃(0.99) = 11.34, r = a − ĝ·û.
//    Deviation from §5.3, stated: §5.3 takes û = u(θ̂⁻) and P_θ from the angle filter F3; as a
//    graph node F1 has no access to F3 without a cycle, so F1 tracks its own gravity direction û
//    (propagated with the gyro, û ← exp(−[ω]×dt)·û, corrected by accepted samples with a scalar
//    gain) and its tilt variance p_u (grows by σ_ω²·T̄·dt: σ_ω per sample at the median rate as
//    a density, (σ_ω T)² per sample on a regular log). With isotropic noise
//    S_a = ĝ² p_u (I − ûûᵀ) + (σ_a² + σ_qs²) I, so d² = r∥²/s₀ + r⊥²/(ĝ² p_u + s₀) in closed form.
//    Lock-out guard: after `lockout_s` without an accept while ‖ω‖ < ω_qs, the norm test
//    alone decides (and the next accept re-seeds û). Needs the gyro.
//  - re-acquisition (§5.3): after `reacquire_s` without an accept, P_g += σ_re² once.
//  - rest (ALGORITHM §13.6, VQF's rest detector, fusegraph/math/rest_detector.hpp): while the
//    gyro and the accelerometer have stayed within their thresholds of their low-passed values
//    for `rest.min_duration`, the sample is quasi-static whatever the other tests say; when the
//    norm test rejected it, ĝ is re-seeded from the low-passed ‖a‖ (P_g = R_g) and û from a.
//    Why: false accepts in long motion can walk ĝ off by a metre per second squared (BROAD
//    trial 25: ĝ 9.85 → 8.44 m/s² in 100 s of hand-held tapping), after which the norm test
//    rejects even true rest forever. The gyro at rest is the evidence that needs no ĝ.
//  - stuck sensor (issue 13 item 3; `stuck_s`, 0 = off): a real sensor's noise never repeats
//    every accelerometer and gyro channel bit for bit over many samples (BROAD: runs of at most 5
//    repeated samples, 17 ms; fusegraph/math/frozen_sensor.hpp, counted in median sample
//    periods). Once the readings have been identical for `stuck_s`, the sensor is
//    taken as frozen: raw = 0 (a frozen reading looks like rest with a biased gyro), and when it
//    reports again the samples are handled as after a long gap (û re-seeded, QRI re-earned):
//    û was propagated with the frozen rate meanwhile and would lock the vector test out.
// Missing input (non-finite accel): counted, F1 predicts only, raw = 0 (QRI drops).
//
// Invariants: P_g > 0 and finite; û unit; outputs always finite. No allocation in step().
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "fusegraph/math/frozen_sensor.hpp"
#include "fusegraph/math/rest_detector.hpp"

namespace fusegraph::hybrid {

// The defaults are the parameter set for real recordings (issue 10: gyro gate, vector test and
// rest re-seeding on); seed() is §5.3 as the seed specified it (norm test and debounce only).
struct GravityMonitorConfig {
  double gravity = 9.80665;    // initial ĝ, m/s²
  double p0 = 0.1 * 0.1;       // P_g,0, (m/s²)²
  double q_g = 1e-6;           // scale drift, (m/s²)²/s
  double sigma_norm = 0.0147;  // σ_‖a‖ ≈ per-axis accelerometer noise, m/s² (§5.7 at 200 Hz)
  double sigma_qs = 0.1;       // tolerated micro-acceleration, m/s² (the main tuning knob)
  double kappa = 3.0;          // gate, standard deviations
  double debounce_s = 0.05;    // N_on as a duration, s (§5.3: 50 ms)
  double forget_min_off_s = 0.0;  // QRI = 0 run needed before γ_f fires, s; 0 = seed
  double gyro_gate = 1.5;         // ω_qs, rad/s; 0 = off (ALGORITHM §13.3)
  bool vector_test = true;
  double vector_threshold = 11.34;  // χ²₃(0.99)
  double sigma_gyro = 1.75e-3;      // σ_ω per sample, rad/s (vector test's p_u growth)
  double lockout_omega = 1.5;       // ‖ω‖ below which the lock-out guard counts, rad/s
  double lockout_s = 10.0;          // s
  double reacquire_s = 10.0;        // s; 0 = off
  double sigma_reacquire = 0.2;     // m/s²
  bool rest_reseed = true;          // rest overrides the tests and re-seeds ĝ, û
  RestDetectorParams rest;          // VQF's thresholds: 2 °/s, 0.5 m/s², 1.5 s
  double stuck_s = 0.0;             // s of bit-identical readings taken as a frozen sensor; 0 = off

  /// §5.3 as the seed has it: the norm test and the debounce, no gyro gate, vector test or rest.
  static GravityMonitorConfig seed() {
    GravityMonitorConfig c;
    c.gyro_gate = 0.0;
    c.vector_test = false;
    c.rest_reseed = false;
    return c;
  }
};

struct GravityMonitorOutput {
  bool raw = false;          // this sample passed every test (or the sensor is at rest)
  bool rest = false;         // the rest detector holds
  bool qri = false;          // debounced quasi-static regime indicator γ_g
  bool gamma_f = true;       // 0 on the QRI 0→1 step (forgetting trigger)
  double g_hat = 0.0;        // ĝ after this step, m/s²
  double innovation = 0.0;   // e = ‖a‖ − ĝ⁻, m/s²
  double s = 0.0;            // S_g, (m/s²)²
  double mahalanobis = 0.0;  // d² of the vector test (0 when off or another test rejected)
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
  /// One sample, `dt` (s) after the previous one, `median_dt` the recording's median dt (s);
  /// `long_gap`: the dt was a long gap (re-acquire). `gyro` may be null (no gyro connected:
  /// gyro gate and vector test off). The first sample has dt = 0.
  const GravityMonitorOutput& step(const Eigen::Vector3d& accel, const Eigen::Vector3d* gyro,
                                   double dt, double median_dt, bool long_gap = false);

  /// Sets ĝ, σ_‖a‖ and (if > 0) σ_ω from a rest period (§13.1): accelerometer mean norm and
  /// per-axis noise, gyro per-axis noise. Non-finite or non-positive values are ignored.
  void set_rest_statistics(double gravity, double sigma_norm, double sigma_gyro = 0.0);

  const GravityMonitorConfig& config() const { return config_; }
  const GravityMonitorOutput& output() const { return out_; }
  double p_g() const { return p_g_; }
  std::int64_t missing() const { return missing_; }
  std::int64_t reacquisitions() const { return reacquisitions_; }
  std::int64_t lockouts() const { return lockouts_; }
  std::int64_t rest_reseeds() const { return rest_reseeds_; }
  /// Runs of identical readings that lasted stuck_s (frozen sensor).
  std::int64_t stuck_runs() const { return frozen_sensor_.runs(); }

 private:
  bool vector_test(const Eigen::Vector3d& a, const Eigen::Vector3d& gyro, double g_pred, double dt,
                   double median_dt, bool needed);
  void track_direction(const Eigen::Vector3d& a);

  GravityMonitorConfig config_;
  GravityMonitorOutput out_;
  double g_hat_ = 9.80665;
  double p_g_ = 0.01;
  double run_ = 0.0;           // s covered by the current run of raw accepts
  double off_run_ = 0.0;       // s covered by the current QRI = 0 run
  double since_accept_ = 0.0;  // s since the last accept
  bool reacquired_ = false;
  bool qri_prev_ = false;
  Eigen::Vector3d u_hat_ = Eigen::Vector3d::UnitZ();
  double p_u_ = 1.0;  // rad²
  bool u_seeded_ = false;
  std::int64_t lockout_count_ = 0;
  std::int64_t missing_ = 0;
  std::int64_t reacquisitions_ = 0;
  std::int64_t lockouts_ = 0;
  RestDetector rest_;
  std::int64_t rest_reseeds_ = 0;
  FrozenSensor frozen_sensor_;  // stuck_s
};

}  // namespace fusegraph::hybrid
