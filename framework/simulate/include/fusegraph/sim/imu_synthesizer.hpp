// Sensor readings from a ground-truth motion: the IMU error model of ALGORITHM §2.1, §2.4, §6.4
// and §8.1, then the raw channel model.
//
// Per sample k (t_k = k / f_s):
//   f_b     = Rᵀ·(a_world + [0, 0, g])                            true specific force
//   b(t)    = b₀ + b_rw(t) + b_gm(t) + c_T·(T − T_ref) + Σ jumps    true gyro bias (body, rad/s)
//             b_rw: random walk, b_rw(t_{k+1}) = b_rw(t_k) + σ_rw·√T_m·n_k
//             b_gm: first-order Gauss–Markov (the coloured error of §2.4 / §6.1, the 6-state
//             model's η), b_gm(t_{k+1}) = φ·b_gm(t_k) + σ_gm·√(1 − φ²)·n_k, φ = e^(−T_m/τ),
//             started from its stationary distribution N(0, σ_gm²)
//             jumps: Poisson events (rate per second of *dynamic* motion), N(0, σ_j² I) each:
//             the non-stationary perturbation Δ of §6.4
//   c_j     = (M·x)_j + σ·(1 + ρ·d_k)·n_j                         channel j in SI units
//             x = ω_b + b for the gyros, f_b for the accelerometers; d_k = 1 in dynamic phases
//   V_j     = k_j·c_j + α_j + β_j·(T − T_ref)                      raw channel (§2.1)
// The noise, the random walk and the jumps use separate RNG streams (signals.hpp: make_stream).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "fusegraph/sim/trajectory.hpp"

namespace fusegraph::sim {

/// The channels of one sensor type: channel j measures body axis `axis[j]` (M has one 1 a row).
struct ChannelSet {
  std::vector<std::string> names;
  std::vector<int> axis;
  Eigen::VectorXd gain;     // k_j, raw unit per SI unit
  Eigen::VectorXd offset;   // α_j, raw unit
  Eigen::VectorXd thermal;  // β_j, raw unit per °C
  std::string raw_unit;     // "V", or the SI unit for a triad in SI

  int size() const { return static_cast<int>(names.size()); }
  /// M (channels × 3).
  Eigen::MatrixXd layout_matrix() const;
  /// V_j = k_j·c_j + α_j + β_j·(T − T_ref).
  double to_raw(int j, double si, double temperature, double reference) const;
  /// ĉ_j = (V_j − α_j − β_j·(T − T_ref)) / k_j (ALGORITHM §2.2).
  double to_si(int j, double raw, double temperature, double reference) const;
};

struct ChannelModel {
  std::string layout;                   // "triad" or "seed4"
  double reference_temperature = 25.0;  // °C, T_ref
  ChannelSet gyro, accel;

  /// Three axes in SI units: gx, gy, gz (rad/s), ax, ay, az (m/s²); k = 1, α = β = 0.
  static ChannelModel triad();
  /// The seed's layout (§2.1): channels 1x, 2x, 1y, 2y, M = [[1,0,0],[1,0,0],[0,1,0],[0,0,1]],
  /// raw unit V, with default gains, offsets and thermal coefficients of a 2008-era analogue IMU.
  static ChannelModel seed4();
};

struct ImuErrorConfig {
  double sample_rate = 200.0;       // Hz
  double gravity = 9.80665;         // m/s²
  double gyro_noise_std = 1.75e-3;  // rad/s per sample and channel (§5.7 at 200 Hz)
  double accel_noise_std = 0.0147;  // m/s² per sample and channel
  double nonstationary_gain = 1.0;  // ρ: noise std × (1 + ρ) in dynamic phases
  Eigen::Vector3d gyro_bias_initial = Eigen::Vector3d(0.02, -0.015, 0.01);   // rad/s
  double gyro_bias_random_walk = 1e-4;                                       // rad/s/√s
  Eigen::Vector3d gyro_bias_thermal = Eigen::Vector3d(2e-4, -1e-4, 1.5e-4);  // rad/s/°C
  double gyro_markov_std = 0.0;    // rad/s, stationary std σ_gm of b_gm (0: off)
  double gyro_markov_tau = 100.0;  // s, correlation time τ of b_gm
  double bias_jump_rate = 0.0;     // 1/s of dynamic motion
  double bias_jump_std = 0.01;     // rad/s per axis
};

/// Everything known about one sample: truth and measurement.
struct ImuSample {
  std::int64_t index = 0;
  double t = 0.0;
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d body_rate = Eigen::Vector3d::Zero();       // true ω_b (rad/s)
  Eigen::Vector3d specific_force = Eigen::Vector3d::Zero();  // true f_b (m/s²)
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();       // true b (rad/s)
  double temperature = 25.0;
  bool quasi_static = true;
  Eigen::VectorXd gyro_raw, accel_raw;  // channel readings, raw units (sized once)
};

class ImuSynthesizer {
 public:
  ImuSynthesizer(const Trajectory& trajectory, const ImuErrorConfig& errors,
                 const ChannelModel& channels, std::uint64_t seed);

  std::int64_t sample_count() const { return count_; }
  /// Fills `out` with the next sample; false after the last one.
  bool next(ImuSample& out);

 private:
  const Trajectory& trajectory_;
  ImuErrorConfig errors_;
  ChannelModel channels_;
  std::int64_t count_ = 0;
  std::int64_t k_ = 0;
  Eigen::Vector3d bias_walk_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d bias_jumps_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d bias_markov_ = Eigen::Vector3d::Zero();
  std::mt19937_64 noise_rng_, walk_rng_, jump_rng_, markov_rng_;
  // One distribution per stream: std::normal_distribution caches a second variate.
  std::normal_distribution<double> noise_normal_{0.0, 1.0}, walk_normal_{0.0, 1.0},
      jump_normal_{0.0, 1.0}, markov_normal_{0.0, 1.0};
  std::uniform_real_distribution<double> jump_uniform_{0.0, 1.0};
};

}  // namespace fusegraph::sim
