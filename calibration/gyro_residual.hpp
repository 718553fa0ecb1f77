// The gyro's rotation residual (ALGORITHM §3.4.2 [L: imu_tk MultiPosGyroResidual, adapted to
// the seed's per-channel model]), used by gyro_calibration.cc. Ceres types appear only as the
// Jet template argument.
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <array>
#include <vector>

#include "calibration_internal.hpp"

namespace fusegraph::calib {

inline double scalar(double v) { return v; }
template <typename J>
double scalar(const J& v) {
  return v.a;
}

// One transition between static poses i and i+1: bias-removed raw gyro samples d_j(t) (row-major,
// n × m), the calibrated gravity directions u_i, u_{i+1}. For each combo (one channel per axis)
// the body rotation is integrated (ALGORITHM §3.4.2, exponential map on the trapezoid rate) and
// the residual is (R_{i→i+1}ᵀ u_i − u_{i+1}) / σ. Blocks: [k_0..k_{m−1}] signed gains, then
// (optionally) the 6 off-diagonal terms of T_g.
struct TransitionResidual {
  const ChannelLayout* layout;
  std::vector<double> d;
  std::size_t m;
  double dt;
  Eigen::Vector3d u0, u1;
  double sigma;
  bool misalignment;
  bool full_turn = false;  // known whole number of turns: R must be the identity

  template <typename T>
  void rate(const T* k, const T* t, std::size_t row, const std::array<int, 3>& c, T* w) const {
    T x[3];
    for (int a = 0; a < 3; ++a) x[a] = T(d[row * m + static_cast<std::size_t>(c[a])]) / k[c[a]];
    if (misalignment) {
      w[0] = x[0] + t[0] * x[1] + t[1] * x[2];
      w[1] = t[2] * x[0] + x[1] + t[3] * x[2];
      w[2] = t[4] * x[0] + t[5] * x[1] + x[2];
    } else {
      w[0] = x[0], w[1] = x[1], w[2] = x[2];
    }
  }

  template <typename T>
  bool operator()(T const* const* p, T* r) const {
    const T* k = p[0];
    const T* t = misalignment ? p[1] : nullptr;
    const std::size_t n = d.size() / m;
    int out = 0;
    for (const auto& c : layout->combos) {
      T q[4] = {T(1), T(0), T(0), T(0)};  // body(t) → body(t_i), w first
      T w0[3], w1[3];
      rate(k, t, 0, c, w0);
      for (std::size_t i = 1; i < n; ++i) {
        rate(k, t, i, c, w1);
        T h[3];
        for (int a = 0; a < 3; ++a) h[a] = T(0.5 * dt) * (w0[a] + w1[a]) * T(0.5);  // θ/2
        const T h2 = h[0] * h[0] + h[1] * h[1] + h[2] * h[2];
        // exp([0, h]) to fourth order: |θ| per sample is small (< 0.1 rad).
        const T cw = T(1) - h2 / T(2) + h2 * h2 / T(24);
        const T sv = T(1) - h2 / T(6) + h2 * h2 / T(120);
        const T e[4] = {cw, sv * h[0], sv * h[1], sv * h[2]};
        const T nq[4] = {q[0] * e[0] - q[1] * e[1] - q[2] * e[2] - q[3] * e[3],
                         q[0] * e[1] + q[1] * e[0] + q[2] * e[3] - q[3] * e[2],
                         q[0] * e[2] - q[1] * e[3] + q[2] * e[0] + q[3] * e[1],
                         q[0] * e[3] + q[1] * e[2] - q[2] * e[1] + q[3] * e[0]};
        for (int a = 0; a < 4; ++a) q[a] = nq[a];
        for (int a = 0; a < 3; ++a) w0[a] = w1[a];
      }
      const T norm = ceres::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
      for (auto& v : q) v = v / norm;
      if (full_turn) {  // rotation vector of R ≈ 2·sign(w)·vec(q), near the identity
        const double sgn = scalar(q[0]) < 0.0 ? -2.0 : 2.0;
        for (int a = 1; a < 4; ++a) r[out++] = T(sgn) * q[a] / T(sigma);
        continue;
      }
      // Rᵀ u0 with R = R(q): rotate by the conjugate.
      const T vx = T(u0.x()), vy = T(u0.y()), vz = T(u0.z());
      const T w = q[0], x = -q[1], y = -q[2], z = -q[3];
      const T tx = T(2) * (y * vz - z * vy), ty = T(2) * (z * vx - x * vz),
              tz = T(2) * (x * vy - y * vx);
      const T rx = vx + w * tx + (y * tz - z * ty);
      const T ry = vy + w * ty + (z * tx - x * tz);
      const T rz = vz + w * tz + (x * ty - y * tx);
      r[out++] = (rx - T(u1.x())) / T(sigma);
      r[out++] = (ry - T(u1.y())) / T(sigma);
      r[out++] = (rz - T(u1.z())) / T(sigma);
    }
    return true;
  }
};

}  // namespace fusegraph::calib
