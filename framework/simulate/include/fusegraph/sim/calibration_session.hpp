// A static multi-pose calibration session (ALGORITHM §3.1): an initial static period, then at
// each of several temperatures a sequence of poses, each held still, with smooth rotations between
// them; between temperature blocks the sensor rests in its last pose while the temperature moves
// linearly to the next value (an oven soak).
//
// Poses: the six faces (±x, ±y, ±z up) first, then uniformly random orientations, fresh for each
// temperature block. A rotation from pose q_a to q_b follows the geodesic
// q(t) = q_a ⊗ exp(s(τ)·φ·u/2), s the smooth step of signals.hpp, so ω_b = ṡ·φ·u exactly.
// During a rotation the sensor point also moves: a_world = a_r·sin(2πτ)·d (zero net velocity).
#pragma once

#include <cstdint>
#include <vector>

#include "fusegraph/sim/trajectory.hpp"

namespace fusegraph::sim {

struct CalibrationSessionConfig {
  double initial_static = 30.0;    // s, first static period (noise level, gyro bias)
  double hold = 3.0;               // s, each pose held still
  double rotation_time = 2.0;      // s, each rotation between poses
  double soak = 10.0;              // s, still, temperature moving to the next block's value
  int poses_per_temperature = 12;  // ≥ 6: the six faces, then random poses
  std::vector<double> temperatures = {10.0, 25.0, 40.0};  // °C, one block each
  double rotation_accel = 0.3;                            // m/s², translation during rotations
};

/// One segment of the session.
struct SessionSegment {
  enum class Kind { kStatic, kRotation };
  Kind kind = Kind::kStatic;
  double start = 0.0, end = 0.0;
  Eigen::Quaterniond from = Eigen::Quaterniond::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();        // rotation axis in the `from` body frame
  double angle = 0.0;                                     // rad
  double temperature_from = 25.0, temperature_to = 25.0;  // °C (linear over the segment)
  Eigen::Vector3d accel_direction = Eigen::Vector3d::Zero();
};

class CalibrationTrajectory final : public Trajectory {
 public:
  CalibrationTrajectory(const CalibrationSessionConfig& config, std::uint64_t seed);

  Eigen::Quaterniond orientation(double t) const override;
  Eigen::Vector3d body_rate(double t) const override;
  Eigen::Vector3d world_acceleration(double t) const override;
  bool quasi_static(double t) const override;
  double temperature(double t) const override;
  double duration() const override;

  const std::vector<SessionSegment>& segments() const { return segments_; }
  const SessionSegment& segment_at(double t) const;

 private:
  CalibrationSessionConfig config_;
  std::vector<SessionSegment> segments_;
};

}  // namespace fusegraph::sim
