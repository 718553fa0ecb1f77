// A ground-truth motion: orientation, body rate, acceleration and labels as functions of time.
//
// Frames (DESIGN "Frames and units"): world ENU, orientation q = rotation sensor→world (w first),
// specific force f_b = Rᵀ·(a_world + [0, 0, g]). Implementations give the orientation as a smooth
// function with an analytic derivative, and `body_rate` is computed from it exactly:
// ω_b = 2·vec(q* ⊗ q̇). Integrating `body_rate` therefore reproduces `orientation`.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace fusegraph::sim {

class Trajectory {
 public:
  virtual ~Trajectory() = default;
  /// Rotation sensor→world (unit quaternion).
  virtual Eigen::Quaterniond orientation(double t) const = 0;
  /// Body-frame angular rate (rad/s), exactly consistent with `orientation`.
  virtual Eigen::Vector3d body_rate(double t) const = 0;
  /// Acceleration of the sensor point in the world frame, gravity excluded (m/s²).
  virtual Eigen::Vector3d world_acceleration(double t) const = 0;
  /// True label: quasi-static (only micro-acceleration; static poses in a calibration session).
  virtual bool quasi_static(double t) const = 0;
  /// Sensor temperature (°C).
  virtual double temperature(double t) const = 0;
  /// Length of the motion (s).
  virtual double duration() const = 0;
};

/// ω_b = 2·vec(q* ⊗ q̇) for a unit q and its time derivative q̇ (any normalisation drift removed).
Eigen::Vector3d body_rate_from_derivative(const Eigen::Quaterniond& q,
                                          const Eigen::Quaterniond& q_dot);

}  // namespace fusegraph::sim
