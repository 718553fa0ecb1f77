#include "fusegraph/sim/calibration_session.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "fusegraph/sim/signals.hpp"

namespace fusegraph::sim {
namespace {

Eigen::Quaterniond about(const Eigen::Vector3d& axis, double angle) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis));
}

/// The six faces: the sensor axis ±z, ±x, ±y pointing up (R·axis = e_z).
std::vector<Eigen::Quaterniond> faces() {
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY();
  return {Eigen::Quaterniond::Identity(),  about(x, std::numbers::pi),
          about(y, -std::numbers::pi / 2), about(y, std::numbers::pi / 2),
          about(x, std::numbers::pi / 2),  about(x, -std::numbers::pi / 2)};
}

Eigen::Quaterniond random_orientation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));  // uniform on SO(3) once normalised
  q.normalize();
  return q;
}

}  // namespace

CalibrationTrajectory::CalibrationTrajectory(const CalibrationSessionConfig& config,
                                             std::uint64_t seed)
    : config_(config) {
  if (config.poses_per_temperature < 6) {
    throw std::invalid_argument("calibration session: poses_per_temperature must be >= 6");
  }
  if (config.temperatures.empty()) {
    throw std::invalid_argument("calibration session: at least one temperature is needed");
  }
  if (!(config.hold > 0.0) || !(config.rotation_time > 0.0) || config.initial_static < 0.0 ||
      config.soak < 0.0) {
    throw std::invalid_argument("calibration session: hold and rotation_time must be > 0");
  }
  std::mt19937_64 rng = make_stream(seed, 10);
  std::uniform_real_distribution<double> heading(-std::numbers::pi, std::numbers::pi);
  std::normal_distribution<double> n(0.0, 1.0);

  double t = 0.0;
  Eigen::Quaterniond current = Eigen::Quaterniond::Identity();
  double temperature = config.temperatures.front();
  auto hold = [&](double length, double t_from, double t_to) {
    if (length <= 0.0) return;
    SessionSegment s;
    s.kind = SessionSegment::Kind::kStatic;
    s.start = t;
    s.end = t + length;
    s.from = current;
    s.temperature_from = t_from;
    s.temperature_to = t_to;
    segments_.push_back(s);
    t = s.end;
  };
  auto rotate_to = [&](const Eigen::Quaterniond& target) {
    Eigen::Quaterniond d = current.conjugate() * target;
    if (d.w() < 0.0) d.coeffs() = -d.coeffs();
    const double sin_half = d.vec().norm();
    if (sin_half < 1e-12) return;
    SessionSegment s;
    s.kind = SessionSegment::Kind::kRotation;
    s.start = t;
    s.end = t + config.rotation_time;
    s.from = current;
    s.axis = d.vec() / sin_half;
    s.angle = 2.0 * std::atan2(sin_half, d.w());
    s.temperature_from = s.temperature_to = temperature;
    Eigen::Vector3d dir(n(rng), n(rng), n(rng));
    s.accel_direction = dir.normalized();
    segments_.push_back(s);
    t = s.end;
    current = target;
  };

  hold(config.initial_static, temperature, temperature);
  for (std::size_t b = 0; b < config.temperatures.size(); ++b) {
    if (b > 0) {  // oven soak: still, the temperature moves to the block's value
      hold(config.soak, temperature, config.temperatures[b]);
      temperature = config.temperatures[b];
    }
    std::vector<Eigen::Quaterniond> poses;
    for (const Eigen::Quaterniond& f : faces()) {
      poses.push_back(about(Eigen::Vector3d::UnitZ(), heading(rng)) * f);
    }
    while (static_cast<int>(poses.size()) < config.poses_per_temperature) {
      poses.push_back(random_orientation(rng));
    }
    for (const Eigen::Quaterniond& p : poses) {
      rotate_to(p);
      hold(config.hold, temperature, temperature);
    }
  }
}

double CalibrationTrajectory::duration() const { return segments_.back().end; }

const SessionSegment& CalibrationTrajectory::segment_at(double t) const {
  auto it = std::upper_bound(segments_.begin(), segments_.end(), t,
                             [](double v, const SessionSegment& s) { return v < s.start; });
  if (it == segments_.begin()) return segments_.front();
  return *(it - 1);
}

Eigen::Quaterniond CalibrationTrajectory::orientation(double t) const {
  const SessionSegment& s = segment_at(t);
  if (s.kind == SessionSegment::Kind::kStatic) return s.from;
  const double tau = std::clamp((t - s.start) / (s.end - s.start), 0.0, 1.0);
  return s.from * about(s.axis, smooth_step(tau) * s.angle);
}

Eigen::Vector3d CalibrationTrajectory::body_rate(double t) const {
  const SessionSegment& s = segment_at(t);
  if (s.kind == SessionSegment::Kind::kStatic || t >= s.end) return Eigen::Vector3d::Zero();
  // q = q_a ⊗ exp(s(τ)·φ·u/2)  ⇒  ω_b = ṡ·φ·u (u fixed in the body frame).
  const double length = s.end - s.start;
  const double tau = std::clamp((t - s.start) / length, 0.0, 1.0);
  return (smooth_step_rate(tau) / length * s.angle) * s.axis;
}

Eigen::Vector3d CalibrationTrajectory::world_acceleration(double t) const {
  const SessionSegment& s = segment_at(t);
  if (s.kind == SessionSegment::Kind::kStatic || t >= s.end) return Eigen::Vector3d::Zero();
  const double tau = std::clamp((t - s.start) / (s.end - s.start), 0.0, 1.0);
  return config_.rotation_accel * std::sin(2.0 * std::numbers::pi * tau) * s.accel_direction;
}

bool CalibrationTrajectory::quasi_static(double t) const {
  const SessionSegment& s = segment_at(t);
  return s.kind == SessionSegment::Kind::kStatic || t >= s.end;
}

double CalibrationTrajectory::temperature(double t) const {
  const SessionSegment& s = segment_at(t);
  const double tau = std::clamp((t - s.start) / (s.end - s.start), 0.0, 1.0);
  return s.temperature_from + tau * (s.temperature_to - s.temperature_from);
}

}  // namespace fusegraph::sim
