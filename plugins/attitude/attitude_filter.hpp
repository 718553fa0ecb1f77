// AttitudeFilter: 6D attitude (gyroscope + accelerometer) as a velocity-aided error-state Kalman
// filter. The estimator behind the `attitude_filter` node and both passes of `attitude_smoother`.
//
// Idea (ALGORITHM §13.6, VQF's inertial-frame low-pass, written as a Kalman filter). The body's
// horizontal velocity is bounded: a body that moves comes back, so its dynamic accelerations
// integrate to almost nothing over a few seconds while gravity does not. The filter integrates
// the horizontal specific force, rotated into the world frame with the estimated attitude, into
// a pseudo-velocity v̂. A tilt error ε makes v̂ grow as g·ε·t; the pseudo-measurement "v = 0"
// with white noise of spectral density r_c pulls the tilt back. At steady state this loop is
// exactly a 2nd-order Butterworth low-pass of the accelerometer in the inertial frame with cut-off
// ω_n = √2/τ (README "Why it works"), but as a Kalman filter it also
//   - takes each sample's own dt (continuous-discrete: R_k = r_c/dt, Q_k = q·dt), so any rate,
//     jitter or drop-out needs no parameter change;
//   - estimates the gyro bias jointly: ε̇ = −R·δb couples the bias to the tilt, so the bias is
//     learnt in motion, in every direction the rotations make observable, and strongly at rest;
//   - weighs its correction by its own uncertainty: fast after a start or a gap, slow in steady
//     state, and at rest (zero-velocity update, ZUPT) the tilt and the bias converge in seconds.
//
// State (nominal): q (sensor→ENU, unit), b̂ (gyro bias, rad/s), v̂ (horizontal pseudo-velocity,
// m/s). Error state δx = [δv (2), ε (2, world x/y tilt), δb (3, body)], errors = estimate − true,
// q̂ = exp(ε)⊗q. Heading is not observable in 6D: it is carried by q, never corrected.
//   propagate  q̂ ← q̂ ⊗ exp((ω − b̂)·dt),   v̂ ← v̂ + (R̂ a)_xy·dt                          (1)
//   error      δv̇ = G ε,  G = [[0, g], [−g, 0]];   ε̇ = −R̂_xy δb;   δḃ = w_b                 (2)
//   covariance P ← F P Fᵀ + Q,  F = exp(A dt) (exact, A³ = 0), accumulated over the samples of a
//              correction interval T (20 ms; the loop's bandwidth is ≈ 0.35 rad/s) and applied
//              once, with Q for the white tilt noise over T in closed form
//   measure    z = v̂ = δv + v,  v ~ N(0, r_c/T);   r_c = g² q_ε τ⁴ / 4                       (3)
//   at rest    z = v̂ with R = r_zupt/T (ZUPT), and z = ω_lp − b̂ = −δb + n with R = r_b/T   (4)
//   (white noise of density r over T seconds has variance r/T: one correction per interval
//   carries the information of one per sample, at a fraction of the cost)
//   reset      v̂ −= δv̂,  q̂ ← exp(−ε̂) ⊗ q̂,  b̂ −= δb̂,  δx̂ = 0
//   output     q(t_k) = q̂ ⊗ exp((ω_k − b̂)·L), L = gyro_latency: a sample stamped t_k measured
//              the motion L seconds earlier                                               (5)
//
// Robustness: samples beyond the sensor range or non-finite are rejected (counted by the
// caller); a missing accelerometer sample propagates only; a gap longer than `max_gap` keeps the
// attitude and re-acquires the tilt. Acquisition (at the start, which need not be at rest, and
// after such a gap), as VQF starts its low-pass: for `acquire` seconds (or until rest) the tilt
// is that of the mean specific force in the gyro-integrated frame — of the quasi-static samples
// when quasi-static evidence (the qri input, or |‖a‖ − g| and ‖ω‖ small) has held for
// quasi_static_min — then the filter starts from it at the loop's steady-state covariance
// (a wide tilt σ would make the first seconds a high-bandwidth filter) and with the body's
// velocity unknown (σ = velocity_sigma_acquired) when it ends in motion. A state that has become
// non-finite is re-initialised from the next good sample.
//
// Invariants: q unit; P symmetric positive semi-definite (symmetric update, clamped diagonal);
// every output finite. No allocation in update().
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

#include "error_covariance.hpp"
#include "fusegraph/math/frozen_sensor.hpp"
#include "fusegraph/math/rest_detector.hpp"
#include "fusegraph/math/shock_detector.hpp"

namespace fusegraph::attitude {

struct AttitudeFilterParams {
  double tau_acc = 4.0;        // s: averaging time of the dynamic accelerations
  double gyro_noise = 1.0e-4;  // rad/s/√Hz: gyro white-noise density (tilt random walk)
  // rad/s: initial bias σ (and its cap). Below typical MEMS biases on purpose: in motion the
  // white-velocity model is overconfident, and a wide prior lets the first seconds of motion
  // drive the bias far off (README "Acquisition"); rest still learns any bias in seconds.
  double bias_sigma_init = 0.1 * 0.017453292519943295;
  double bias_random_walk = 1.0e-3 * 0.017453292519943295;  // rad/s/√s
  double bias_max = 5.0 * 0.017453292519943295;             // rad/s: |b̂_i| is clipped here
  bool estimate_bias = true;  // false: b̂ stays at `initial_bias` (smoother pass 2)
  Eigen::Vector3d initial_bias = Eigen::Vector3d::Zero();  // rad/s
  double rest_velocity_noise = 1.0e-3;                     // m/s·√s: ZUPT noise density at rest
  // rad/s·√s: bias measurement noise density at rest. The measurement is the low-passed gyro,
  // whose noise at the frequencies the filter averages over has the gyro's own density: no
  // smaller than gyro_noise, or the bias σ is overconfident (3e-5 gave errors of 2.1σ RMS).
  double rest_bias_noise = 1.0e-4;
  double acquire = 3.0;  // s: the tilt is acquired from the mean specific force over this long
  double tilt_sigma_max = 20.0 * 0.017453292519943295;  // rad: cap of the tilt σ
  double quasi_static_accel = 0.5;  // m/s²: | ‖a‖ − g | below this counts as quasi-static
  double quasi_static_gyro = 0.5;   // rad/s: ‖ω‖ below this counts as quasi-static
  double quasi_static_min = 0.5;    // s: quasi-static evidence must hold this long
  double max_gap = 0.25;  // s: a longer dt is not bridged with the interpolated rate: re-acquire
  // s: a frozen sensor. A noisy sensor never repeats every gyro and accelerometer channel bit for
  // bit over many samples (BROAD: runs of at most 5 samples, 17 ms); a frozen one (a stalled bus
  // returning its last registers) looks exactly like rest with a biased gyro. Once the readings
  // have been identical this long they are rejected, so the fresh reading after them spans the
  // frozen time (beyond max_gap: the tilt is re-acquired). FrozenSensor, counted in nominal
  // sample periods. 0 = off.
  double stuck_time = 0.1;
  // rad/s: a one-sample gyro outlier. A sample more than this (on any axis) from the mean of
  // its two neighbours, which agree with each other to half of it, is an excursion no body makes
  // (band-limited motion far below the Nyquist rate; BROAD's largest change between consecutive
  // samples is 6.7 rad/s, in the tapping trial): when the next sample shows it, the outlier's
  // rotation is replaced by that of the neighbours' mean. 0 = off.
  double gyro_spike = 10.0;
  // m/s²: a mechanical shock, a pulse of | ‖a‖ − g | peaking beyond what the body's motion
  // gives (a walking heel strike peaks near 3 g) and at most shock_width wide at half that
  // height (ShockDetector). The rotation the gyro reported through it, θ, is not trusted and
  // the velocity its specific force added, Δv, is no motion of the model: θ² is added to each
  // tilt variance (capped at tilt_sigma_max), Δv² to each velocity variance, so the loop takes
  // the tilt back from the accelerometer at once instead of over τ. 0 = off.
  double shock_accel = 5.0 * 9.80665;
  double shock_width = 0.05;          // s: a wider pulse is motion (dev BROAD's are ≥ 81 ms wide)
  double correction_interval = 0.02;  // s: P is propagated and corrected at most this often
  double gravity = 9.81;              // m/s²
  double accel_max = 160.0;           // m/s²: a larger |a_i| is saturated or absurd: no update
  double gyro_max = 35.0;             // rad/s: a larger |ω_i| is rejected
  RestDetectorParams rest;
  // Sensor timing (README "Sensor timing", docs/RESULTS.md "Sensor timing"). Neither can be
  // told from IMU data alone, only against a reference clock, and a reference synchronised to
  // the IMU's own clock shows none, so the defaults are typical MEMS values that cost little on
  // such a reference and gain most of what BROAD's (hardware-timed) reference shows:
  // s: the accelerometer's delay behind the gyro (its harder digital low-pass); the specific
  // force is rotated with the attitude of its own instant.
  double accel_delay = 0.001;
  // s: how long the IMU's samples lag the motion they measure (the group delay of its filters).
  // The estimate reported at a stamp is the state propagated over this long with the current
  // rate (eq. 5). BROAD's IMU: 2 ms.
  double gyro_latency = 0.001;
  double velocity_sigma_acquired = 1.0;  // m/s: velocity σ when the acquisition ends in motion
  bool rest_updates = true;              // false: no ZUPT or rest bias update (ablation)
};

/// What happened to one sample (the node counts these).
enum class SampleUse : std::uint8_t {
  kUpdated,     // propagated and corrected
  kPropagated,  // propagated only (no usable accelerometer sample)
  kRejected,    // gyro missing, non-finite or beyond range: nothing done
  kReacquired,  // first sample, after a long gap or after a non-finite state: tilt from accel
};

class AttitudeFilter {
 public:
  explicit AttitudeFilter(const AttitudeFilterParams& params = {});
  /// Back to the configured start: no attitude yet, b̂ = initial_bias.
  void reset();

  /// One sample: `gyro` is the body rate over the `dt` seconds that end at this sample, `accel`
  /// the specific force at it (null when missing). `quasi_static` is external evidence (the
  /// gravity monitor's QRI) used to re-acquire the tilt; pass false when there is none.
  /// `nominal_dt` (the running median dt, 0 = unknown): when dt spans several nominal sample
  /// periods (dropped samples), the rate over the missing ones is interpolated between the
  /// previous accepted sample and this one instead of holding this sample's rate.
  SampleUse update(const Eigen::Vector3d& gyro, const Eigen::Vector3d* accel, double dt,
                   bool quasi_static = false, double nominal_dt = 0.0);

  bool initialized() const { return initialized_; }
  const Eigen::Quaterniond& orientation() const { return q_; }
  /// The orientation at this sample's stamp: orientation() propagated over gyro_latency with the
  /// last accepted rate, q̂ ⊗ exp((ω − b̂)·latency) (eq. 5); orientation() when the latency is 0.
  Eigen::Quaterniond orientation_at_stamp() const;
  const Eigen::Vector3d& gyro_bias() const { return bias_; }
  /// Covariance of the world-frame tilt error (ε_x, ε_y), rad².
  const Eigen::Matrix2d& tilt_covariance() const { return p_.ee; }
  const Eigen::Matrix3d& bias_covariance() const { return p_.bb; }
  /// The whole 7×7 error covariance, order [δv, ε, δb].
  Eigen::Matrix<double, 7, 7> covariance() const { return p_.full(); }
  /// Whether the last update() applied the pseudo-measurement v̂ = 0 (it ended a correction
  /// interval that held an accelerometer sample); false on every other sample.
  bool corrected() const { return corrected_; }
  /// Whether the first acquisition has ended: from then on the bias and its covariance are
  /// estimates (during it P_bb is zero, which is no certainty).
  bool acquired() const { return acquired_once_; }
  /// The last pseudo-velocity innovation, its covariance S and NIS (valid when corrected()).
  const Eigen::Vector2d& innovation() const { return innovation_; }
  const Eigen::Matrix2d& innovation_covariance() const { return s_; }
  double nis() const { return nis_; }
  bool at_rest() const { return rest_.at_rest(); }
  const AttitudeFilterParams& params() const { return params_; }
  std::int64_t reacquisitions() const { return reacquisitions_; }
  std::int64_t recoveries() const { return recoveries_; }
  /// Samples rejected as a frozen sensor (stuck_time).
  std::int64_t frozen() const { return frozen_sensor_.samples(); }
  /// One-sample gyro outliers replaced (gyro_spike).
  std::int64_t spikes() const { return spikes_; }
  /// Shocks that grew the tilt covariance (shock_accel).
  std::int64_t shocks() const { return shock_.shocks(); }

 private:
  void clear_state();
  void begin_acquisition(const Eigen::Vector3d& accel);
  /// One acquisition sample (weight dt); `still`: also counted as quasi-static.
  void accumulate(const Eigen::Vector3d& accel, double dt, bool still);
  void end_acquisition(bool at_rest);
  static int missing_steps(double dt, double nominal_dt);
  void integrate(const Eigen::Vector3d& gyro, double dt, int steps);
  /// Ends a correction interval: P ← F P Fᵀ + Q over it, then the updates of eqs. (3), (4).
  void correct(bool rest);
  Eigen::Vector3d delay_compensated(const Eigen::Vector3d& accel,
                                    const Eigen::Vector3d& gyro) const;
  void correct_velocity(double noise);
  void correct_bias_at_rest(double noise);
  /// v̂ −= δv̂, q̂ ← exp(−ε̂) ⊗ q̂, b̂ −= δb̂ (the reset of eq. 4).
  void apply_correction(const Eigen::Vector2d& dv, const Eigen::Vector2d& tilt,
                        const Eigen::Vector3d& db);
  bool quasi_static(const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel) const;

  AttitudeFilterParams params_;
  double r_c_ = 0.0;                                                      // (m/s)²·s, eq. (3)
  double q_tilt_ = 0.0, tilt_cap_ = 0.0, q_bias_ = 0.0, bias_cap_ = 0.0;  // from params_
  RestDetector rest_;
  FrozenSensor frozen_sensor_;  // stuck_time
  ShockDetector shock_;
  Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d bias_ = Eigen::Vector3d::Zero();
  Eigen::Vector2d velocity_ = Eigen::Vector2d::Zero();
  Eigen::Vector3d last_gyro_ = Eigen::Vector3d::Zero();  // previous accepted rate (drop-outs)
  Eigen::Vector2d last_accel_world_ = Eigen::Vector2d::Zero();  // and horizontal specific force
  bool have_last_accel_ = false;
  ErrorCovariance p_;
  ErrorCovariance::Transition transition_;  // F since the last correction
  double interval_time_ = 0.0;              // s since the last correction
  bool interval_has_accel_ = false, corrected_ = false;
  Eigen::Vector2d innovation_ = Eigen::Vector2d::Zero();
  Eigen::Matrix2d s_ = Eigen::Matrix2d::Zero();
  double nis_ = 0.0;
  bool initialized_ = false;
  // Acquisition: q̂ = correction_ ⊗ (gyro frame); the mean specific force in that frame.
  struct Acquisition {
    Eigen::Vector3d sum_all = Eigen::Vector3d::Zero(), sum_still = Eigen::Vector3d::Zero();
    double time_all = 0.0, time_still = 0.0;
  };
  bool acquiring_ = false, acquired_once_ = false;
  Acquisition acquisition_;
  Eigen::Quaterniond correction_ = Eigen::Quaterniond::Identity();
  double still_time_ = 0.0;  // s of consecutive quasi-static evidence
  std::int64_t reacquisitions_ = 0, recoveries_ = 0;
  // Gyro outlier test: the two previous integrated rates (ω_{k−1}, ω_k), ω_k's dt, and how many
  // of them are consecutive integrated samples (2: the test can run).
  void replace_spike(const Eigen::Vector3d& gyro, double dt);
  Eigen::Vector3d spike_prev_ = Eigen::Vector3d::Zero(), spike_cur_ = Eigen::Vector3d::Zero();
  double spike_dt_ = 0.0;
  int spike_history_ = 0;
  std::int64_t spikes_ = 0;
};

}  // namespace fusegraph::attitude
