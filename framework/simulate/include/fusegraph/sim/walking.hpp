// The walking-robot motion of ALGORITHM §8.1.
//
// Gait: consecutive cycles of period T_c (optionally jittered per cycle). Each cycle starts with a
// quasi-static phase (fraction λ_qs of the cycle: double support, only micro-acceleration) and
// ends with a dynamic phase (swing and weight transfer): gait harmonics and band-limited noise
// under an envelope that rises and falls smoothly over `transition` seconds at each end of the
// phase (1 in between), plus an optional heel-strike half-sine pulse near the end of the phase.
// Orientation: torso roll and pitch sway at the gait frequency plus slow components, and a slow
// yaw sinusoid — all sums of sinusoids, so their derivatives are analytic.
#pragma once

#include <cstdint>
#include <numbers>
#include <vector>

#include "fusegraph/sim/signals.hpp"
#include "fusegraph/sim/trajectory.hpp"

namespace fusegraph::sim {

struct WalkingMotionConfig {
  double duration = 60.0;                                // s
  double gait_period = 1.2;                              // s, T_c
  double period_jitter = 0.0;                            // relative std of each cycle's period
  double quasi_static_fraction = 0.4;                    // λ_qs ∈ [0, 1]
  double sway_roll = 4.0 * std::numbers::pi / 180;       // rad, amplitude at the gait frequency
  double sway_pitch = 3.0 * std::numbers::pi / 180;      // rad
  double slow_tilt = 1.5 * std::numbers::pi / 180;       // rad, slow roll/pitch components
  double slow_period = 20.0;                             // s
  double initial_yaw = 0.0;                              // rad
  double yaw_amplitude = 30.0 * std::numbers::pi / 180;  // rad
  double yaw_period = 60.0;                              // s
  double gait_accel = 1.0;         // m/s², harmonic amplitude (vertical, forward, lateral)
  double dynamic_accel_std = 1.5;  // m/s², band-limited noise in dynamic phases
  double dynamic_band_lo = 1.0;    // Hz
  double dynamic_band_hi = 8.0;    // Hz
  double transition = 0.1;         // s, smooth onset/offset of the dynamic acceleration
  bool heel_strike = false;
  double heel_strike_min = 10.0;       // m/s², pulse peak
  double heel_strike_max = 30.0;       // m/s²
  double heel_strike_duration = 0.02;  // s
  double micro_accel = 0.02;           // m/s², bound per axis of the quasi-static acceleration
  double temperature_start = 25.0;     // °C
  double temperature_ramp = 0.0;       // °C over the run
  double temperature_time_constant =
      0.0;  // s; 0: linear ramp, > 0: T0 + ΔT(1 − e^(−t/τ))/(1 − e^(−D/τ))
};

/// One gait cycle: [start, qs_end) quasi-static, [qs_end, end) dynamic.
struct GaitCycle {
  double start = 0.0;
  double qs_end = 0.0;
  double end = 0.0;
  double strike_start = 0.0;      // heel-strike pulse start (s); inside the dynamic phase
  double strike_amplitude = 0.0;  // m/s²; 0: none
};

class WalkingTrajectory final : public Trajectory {
 public:
  /// Draws the random parts of the motion (phases, multisines, cycle jitter, pulse amplitudes)
  /// from `seed`; the same seed gives the same motion.
  WalkingTrajectory(const WalkingMotionConfig& config, std::uint64_t seed);

  Eigen::Quaterniond orientation(double t) const override;
  Eigen::Vector3d body_rate(double t) const override;
  Eigen::Vector3d world_acceleration(double t) const override;
  bool quasi_static(double t) const override;
  double temperature(double t) const override;
  double duration() const override { return config_.duration; }

  /// Roll, pitch, yaw (rad) and their time derivatives, analytically.
  Eigen::Vector3d euler(double t) const;
  Eigen::Vector3d euler_rate(double t) const;
  const std::vector<GaitCycle>& cycles() const { return cycles_; }
  /// The cycle containing t (the last one for t past the end).
  const GaitCycle& cycle_at(double t) const;

 private:
  WalkingMotionConfig config_;
  HarmonicSum roll_, pitch_, yaw_;
  HarmonicSum noise_[3];  // band-limited dynamic acceleration, world axes
  HarmonicSum micro_[3];  // micro-acceleration, world axes
  double lateral_phase_ = 0.0;
  std::vector<GaitCycle> cycles_;
};

}  // namespace fusegraph::sim
