// A small synthetic biped-torso IMU generator for the hybrid filter tests (ALGORITHM §8.1):
// torso roll/pitch sway at the gait period, slow yaw, gait cycles split into quasi-static and
// dynamic phases (known labels), band-limited dynamic acceleration in the dynamic phases, gyro
// bias with a thermal-like ramp, white noise. Ground truth: attitude and labels.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "fusegraph/math/rotation.hpp"

namespace fusegraph::test {

struct GaitScenario {
  double rate = 200.0;          // Hz
  double duration = 60.0;       // s
  double gait_period = 1.2;     // T_c, s
  double quasi_static = 0.4;    // fraction λ_qs of each cycle without dynamic acceleration
  double sway_roll = 0.07;      // rad
  double sway_pitch = 0.05;     // rad
  double dynamic_accel = 1.5;   // m/s², band-limited, in the dynamic phases
  double micro_accel = 0.02;    // m/s², quasi-static phases
  double sigma_accel = 0.0147;  // m/s² per sample
  double sigma_gyro = 1.75e-3;  // rad/s per sample
  Eigen::Vector3d bias0{0.02, -0.015, 0.01};   // rad/s
  Eigen::Vector3d bias_ramp{1e-4, 1e-4, 0.0};  // rad/s per s
  double drift_q = 1e-6;    // q_d the filters should use for this bias ramp, (rad/s)²/s
  double rest_start = 0.0;  // s of complete rest at the start
  double gravity = 9.81;
  unsigned seed = 1;
};

struct GaitSample {
  double t = 0.0;
  Eigen::Vector3d gyro, accel;  // measured
  Eigen::Vector3d euler;        // true ZYX angles
  Eigen::Quaterniond q;         // true sensor→world
  Eigen::Vector3d bias;         // true gyro bias
  bool quasi_static = true;     // label: no dynamic acceleration
};

inline std::vector<GaitSample> generate_gait(const GaitScenario& s) {
  std::mt19937_64 rng(s.seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  const double dt = 1.0 / s.rate, pi = std::numbers::pi;
  const int count = static_cast<int>(s.duration * s.rate);
  std::vector<GaitSample> out;
  out.reserve(count);
  Eigen::Vector3d a_dyn = Eigen::Vector3d::Zero();
  const double alpha = std::exp(-dt / 0.05);  // 50 ms band limit
  const double w = 2.0 * pi / s.gait_period;
  for (int k = 0; k < count; ++k) {
    GaitSample g;
    g.t = k * dt;
    const double tm = std::max(0.0, g.t - s.rest_start);  // motion time
    const bool moving = g.t >= s.rest_start;
    // Attitude and its rate (analytic), then the body rate ω = E⁻¹(θ)·θ̇.
    const double m = moving ? 1.0 : 0.0;
    const Eigen::Vector3d th(
        m * (s.sway_roll * std::sin(w * tm) + 0.05 * std::sin(0.1 * tm)),
        m * (s.sway_pitch * std::sin(2.0 * w * tm + 0.3) + 0.03 * std::sin(0.07 * tm)),
        m * 0.5 * std::sin(0.05 * tm));
    const Eigen::Vector3d th_dot(
        m * (s.sway_roll * w * std::cos(w * tm) + 0.005 * std::cos(0.1 * tm)),
        m * (s.sway_pitch * 2.0 * w * std::cos(2.0 * w * tm + 0.3) + 0.0021 * std::cos(0.07 * tm)),
        m * 0.025 * std::cos(0.05 * tm));
    const Eigen::Vector3d omega = rotation::euler_rate_matrix_inverse<double>(th) * th_dot;
    const double phase = std::fmod(tm, s.gait_period) / s.gait_period;
    g.quasi_static = !moving || phase < s.quasi_static;
    const double sigma_dyn = g.quasi_static ? s.micro_accel : s.dynamic_accel;
    for (int i = 0; i < 3; ++i) {
      a_dyn(i) = alpha * a_dyn(i) + std::sqrt(1.0 - alpha * alpha) * sigma_dyn * unit(rng);
    }
    if (g.quasi_static) a_dyn *= std::min(1.0, s.micro_accel / (a_dyn.norm() + 1e-12));
    const Eigen::Matrix3d r = rotation::euler_to_matrix<double>(th);
    g.euler = th;
    g.q = Eigen::Quaterniond(r);
    g.bias = s.bias0 + s.bias_ramp * g.t;
    const Eigen::Vector3d f_world = Eigen::Vector3d(0, 0, s.gravity) + a_dyn;
    for (int i = 0; i < 3; ++i) {
      g.gyro(i) = omega(i) + g.bias(i) + s.sigma_gyro * unit(rng);
    }
    g.accel = r.transpose() * f_world;
    for (int i = 0; i < 3; ++i) g.accel(i) += s.sigma_accel * unit(rng);
    out.push_back(g);
  }
  return out;
}

/// Inclination error (deg) between two sensor→world quaternions (BROAD metric, data README).
inline double inclination_error_deg(const Eigen::Quaterniond& est,
                                    const Eigen::Quaterniond& truth) {
  const Eigen::Quaterniond e = est * truth.conjugate();
  const double c = std::sqrt(std::min(1.0, e.w() * e.w() + e.z() * e.z()));
  return 2.0 * std::acos(c) * 180.0 / std::numbers::pi;
}

}  // namespace fusegraph::test
