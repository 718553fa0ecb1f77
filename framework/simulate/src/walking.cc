#include "fusegraph/sim/walking.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "fusegraph/math/rotation.hpp"

namespace fusegraph::sim {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

/// Rotation by `angle` about a unit axis, and its derivative for a rate `rate` of the angle.
Eigen::Quaterniond axis_quaternion(const Eigen::Vector3d& axis, double angle) {
  const double h = 0.5 * angle;
  return Eigen::Quaterniond(std::cos(h), std::sin(h) * axis.x(), std::sin(h) * axis.y(),
                            std::sin(h) * axis.z());
}
Eigen::Quaterniond axis_quaternion_rate(const Eigen::Vector3d& axis, double angle, double rate) {
  const double h = 0.5 * angle, r = 0.5 * rate;
  return Eigen::Quaterniond(-r * std::sin(h), r * std::cos(h) * axis.x(),
                            r * std::cos(h) * axis.y(), r * std::cos(h) * axis.z());
}
Eigen::Quaterniond add(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return Eigen::Quaterniond(a.coeffs() + b.coeffs());
}

}  // namespace

WalkingTrajectory::WalkingTrajectory(const WalkingMotionConfig& config, std::uint64_t seed)
    : config_(config) {
  if (!(config.duration > 0.0) || !(config.gait_period > 0.0)) {
    throw std::invalid_argument("walking motion: duration and gait_period must be > 0");
  }
  std::mt19937_64 rng = make_stream(seed, 0);
  std::uniform_real_distribution<double> phase(0.0, kTwoPi);
  const double w_gait = kTwoPi / config.gait_period;
  const double w_slow = kTwoPi / config.slow_period;

  // ALGORITHM §8.1: roll/pitch sway at the gait period plus slow components; yaw a slow sinusoid.
  roll_ = HarmonicSum(0.0);
  roll_.add(config.sway_roll, w_gait, phase(rng));
  roll_.add(config.slow_tilt, w_slow, phase(rng));
  pitch_ = HarmonicSum(0.0);
  pitch_.add(config.sway_pitch, w_gait, phase(rng));
  pitch_.add(0.7 * config.slow_tilt, 1.37 * w_slow, phase(rng));
  yaw_ = HarmonicSum(config.initial_yaw);
  yaw_.add(config.yaw_amplitude, kTwoPi / config.yaw_period, phase(rng));
  lateral_phase_ = phase(rng);

  for (HarmonicSum& n : noise_) {
    n = HarmonicSum::multisine(config.dynamic_accel_std, config.dynamic_band_lo,
                               config.dynamic_band_hi, 16, rng);
  }
  // Micro-acceleration: two sinusoids of amplitude micro/2 per axis, so |m_i| ≤ micro.
  std::uniform_real_distribution<double> slow_frequency(0.2, 2.0);
  for (HarmonicSum& m : micro_) {
    m = HarmonicSum(0.0);
    for (int i = 0; i < 2; ++i) {
      m.add(0.5 * config.micro_accel, kTwoPi * slow_frequency(rng), phase(rng));
    }
  }

  // Gait cycles (§8.1): quasi-static phase first, then the dynamic phase.
  std::normal_distribution<double> jitter(0.0, 1.0);
  std::uniform_real_distribution<double> strike(config.heel_strike_min, config.heel_strike_max);
  const double lambda = std::clamp(config.quasi_static_fraction, 0.0, 1.0);
  double start = 0.0;
  while (start < config.duration) {
    const double period =
        config.gait_period * std::clamp(1.0 + config.period_jitter * jitter(rng), 0.5, 1.5);
    GaitCycle c;
    c.start = start;
    c.end = start + period;
    c.qs_end = start + lambda * period;
    const double dynamic = c.end - c.qs_end;
    const double amplitude = strike(rng);
    if (config.heel_strike && dynamic > config.heel_strike_duration) {
      // The pulse ends at 90 % of the dynamic phase (the foot lands before weight transfer ends).
      c.strike_start = std::max(c.qs_end, c.qs_end + 0.9 * dynamic - config.heel_strike_duration);
      c.strike_amplitude = amplitude;
    }
    cycles_.push_back(c);
    start = c.end;
  }
}

const GaitCycle& WalkingTrajectory::cycle_at(double t) const {
  auto it = std::upper_bound(cycles_.begin(), cycles_.end(), t,
                             [](double v, const GaitCycle& c) { return v < c.start; });
  if (it == cycles_.begin()) return cycles_.front();
  return *(it - 1);
}

Eigen::Vector3d WalkingTrajectory::euler(double t) const {
  return {roll_.value(t), pitch_.value(t), yaw_.value(t)};
}

Eigen::Vector3d WalkingTrajectory::euler_rate(double t) const {
  return {roll_.rate(t), pitch_.rate(t), yaw_.rate(t)};
}

Eigen::Quaterniond WalkingTrajectory::orientation(double t) const {
  return rotation::euler_to_quaternion<double>(euler(t));  // ALGORITHM §1.1, w ≥ 0
}

Eigen::Vector3d WalkingTrajectory::body_rate(double t) const {
  // q = qz(ψ)·qy(θ)·qx(φ); q̇ by the product rule, then ω_b = 2·vec(q*·q̇).
  const Eigen::Vector3d e = euler(t), r = euler_rate(t);
  const Eigen::Vector3d ux = Eigen::Vector3d::UnitX(), uy = Eigen::Vector3d::UnitY(),
                        uz = Eigen::Vector3d::UnitZ();
  const Eigen::Quaterniond qx = axis_quaternion(ux, e.x()), qy = axis_quaternion(uy, e.y()),
                           qz = axis_quaternion(uz, e.z());
  const Eigen::Quaterniond dqx = axis_quaternion_rate(ux, e.x(), r.x()),
                           dqy = axis_quaternion_rate(uy, e.y(), r.y()),
                           dqz = axis_quaternion_rate(uz, e.z(), r.z());
  const Eigen::Quaterniond q_dot = add(add(dqz * qy * qx, qz * dqy * qx), qz * qy * dqx);
  return body_rate_from_derivative(qz * qy * qx, q_dot);
}

Eigen::Vector3d WalkingTrajectory::world_acceleration(double t) const {
  Eigen::Vector3d a(micro_[0].value(t), micro_[1].value(t), micro_[2].value(t));
  const GaitCycle& c = cycle_at(t);
  if (t < c.qs_end || c.end <= c.qs_end) return a;
  const double yaw = yaw_.value(t);
  const Eigen::Vector3d forward(std::cos(yaw), std::sin(yaw), 0.0);
  const Eigen::Vector3d left(-std::sin(yaw), std::cos(yaw), 0.0);
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  // §8.1: gait harmonics and band-limited noise; the envelope rises over `transition` after the
  // quasi-static phase and falls over `transition` before the next one (smooth steps).
  const double s = std::clamp((t - c.qs_end) / (c.end - c.qs_end), 0.0, 1.0);
  const double ramp = std::max(config_.transition, 1e-9);
  const double envelope = smooth_step(std::min(1.0, (t - c.qs_end) / ramp)) *
                          smooth_step(std::min(1.0, (c.end - t) / ramp));
  const Eigen::Vector3d harmonic =
      config_.gait_accel * (std::sin(2.0 * kTwoPi * s) * up + std::sin(kTwoPi * s) * forward +
                            0.5 * std::sin(kTwoPi * s + lateral_phase_) * left);
  const Eigen::Vector3d noise(noise_[0].value(t), noise_[1].value(t), noise_[2].value(t));
  a += envelope * (harmonic + noise);
  // Heel strike: a half-sine pulse, mostly upward with a braking component.
  if (c.strike_amplitude > 0.0 && t >= c.strike_start &&
      t < c.strike_start + config_.heel_strike_duration) {
    const double pulse = c.strike_amplitude * std::sin(std::numbers::pi * (t - c.strike_start) /
                                                       config_.heel_strike_duration);
    a += pulse * (up - 0.3 * forward);
  }
  return a;
}

bool WalkingTrajectory::quasi_static(double t) const {
  const GaitCycle& c = cycle_at(t);
  return t < c.qs_end;
}

double WalkingTrajectory::temperature(double t) const {
  const double d = config_.duration, tau = config_.temperature_time_constant;
  if (tau > 0.0) {
    return config_.temperature_start +
           config_.temperature_ramp * (1.0 - std::exp(-t / tau)) / (1.0 - std::exp(-d / tau));
  }
  return config_.temperature_start + config_.temperature_ramp * t / d;
}

}  // namespace fusegraph::sim
