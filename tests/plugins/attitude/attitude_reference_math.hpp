// The linear algebra under ReferenceFilter (attitude_reference.hpp), written the long way: rotation
// exponentials through AngleAxisd, the axis-angle rotation onto +z, the dense 7×7 error dynamics
// of eq. (2) and its exact transition, and the steady state of the (δv, ε) block by RK4 on the
// continuous Riccati equation.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace fusegraph::attitude_test {

using Mat7 = Eigen::Matrix<double, 7, 7>;
using Vec7 = Eigen::Matrix<double, 7, 1>;

/// exp of a rotation vector, through AngleAxisd.
inline Eigen::Quaterniond exp_rotation(const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  if (angle == 0.0) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, phi / angle));
}

/// The smallest rotation that takes the direction `from` onto +z, as an axis-angle.
inline Eigen::Quaterniond rotation_onto_up(const Eigen::Vector3d& from_any) {
  const Eigen::Vector3d from = from_any.normalized();
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d axis = from.cross(z);
  const double s = axis.norm(), c = from.dot(z);
  if (s == 0.0) {
    return c > 0.0
               ? Eigen::Quaterniond::Identity()
               : Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()));
  }
  return Eigen::Quaterniond(Eigen::AngleAxisd(std::atan2(s, c), axis / s));
}

inline Eigen::Matrix3d skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d m;
  m << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
  return m;
}

/// The dense error-dynamics matrix of eq. (2) for the attitude with rotation matrix r.
inline Mat7 error_dynamics(double gravity, const Eigen::Matrix3d& r) {
  Mat7 a = Mat7::Zero();
  a(0, 3) = gravity;                      // δv̇_x =  g ε_y
  a(1, 2) = -gravity;                     // δv̇_y = −g ε_x
  a.block<2, 3>(2, 4) = -r.topRows<2>();  // ε̇ = −R_xy δb
  return a;
}

/// exp(A h) for the nilpotent A of eq. (2) (A³ = 0).
inline Mat7 transition_of(const Mat7& a, double h) {
  return Mat7::Identity() + a * h + a * a * (h * h / 2.0);
}

/// The steady-state covariance of the (δv, ε) block (4×4, order δv_x, δv_y, ε_x, ε_y) of the
/// continuous filter: white tilt noise of density q on ε, δv̇ = G ε, z = δv with spectral noise
/// r_c. RK4 on the Riccati equation Ṗ = AP + PAᵀ + Q_c − P Hᵀ r_c⁻¹ H P from P = 0, in steps of a
/// hundredth of the loop's time scale 1/ω_n (ω_n = (g² q / r_c)^¼ = √2/τ), for 200/ω_n: the
/// error decays as exp(−√2 ω_n t) near the fixed point, so it is gone to rounding (and RK4's
/// fixed point is the root of the right-hand side). Cached per (g, q, r_c).
inline Eigen::Matrix4d steady_state_covariance(double gravity, double q, double r_c) {
  struct Entry {
    double g, q, r;
    Eigen::Matrix4d p;
  };
  static std::vector<Entry> cache;
  for (const Entry& e : cache) {
    if (e.g == gravity && e.q == q && e.r == r_c) return e.p;
  }
  Eigen::Matrix4d a = Eigen::Matrix4d::Zero();
  a(0, 3) = gravity;
  a(1, 2) = -gravity;
  Eigen::Matrix4d qc = Eigen::Matrix4d::Zero();
  qc(2, 2) = qc(3, 3) = q;
  Eigen::Matrix<double, 2, 4> h = Eigen::Matrix<double, 2, 4>::Zero();
  h.leftCols<2>().setIdentity();
  const Eigen::Matrix4d hrh = h.transpose() * h / r_c;
  auto rhs = [&](const Eigen::Matrix4d& p) -> Eigen::Matrix4d {
    return a * p + p * a.transpose() + qc - p * hrh * p;
  };
  const double step = 0.01 / std::pow(gravity * gravity * q / r_c, 0.25);
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Matrix4d k1 = rhs(p), k2 = rhs(p + 0.5 * step * k1), k3 = rhs(p + 0.5 * step * k2),
                          k4 = rhs(p + step * k3);
    const Eigen::Matrix4d next = p + step / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    p = 0.5 * (next + next.transpose());
  }
  cache.push_back({gravity, q, r_c, p});
  return p;
}

}  // namespace fusegraph::attitude_test
