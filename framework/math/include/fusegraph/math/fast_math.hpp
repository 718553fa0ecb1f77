// Double-precision replacements for the libm calls on the per-sample hot path of the hybrid
// filter (DESIGN "Performance"): atan2, the ZYX Euler angles of a rotation matrix and their sin/cos
// (with 1/cos θ2 for E and J), the accelerometer tilt (ALGORITHM §1.3) and the tilt innovation
// against an attitude in one atan2 per axis, and the exact one-sample attitude propagation (§1.2,
// §13.2). Same results as std::atan2 / fusegraph::rotation to rounding (a few ulp, tested against
// them); special values (zeros, infinities, NaN, tiny ratios) fall back to std::atan2.
// Written for a latency-bound filter step: short dependency chains (Estrin's scheme, square root
// and division side by side) and scalar stores where the caller reads scalars back (a 16-byte load
// of separately stored scalars stalls on store forwarding).
//
// fast_math::atan2(y, x): |y/x| or |x/y| reduced to t ∈ [0, 1]; c_k = k/16 ≤ t (k = ⌊16t⌋), and
//   atan t = atan c_k + atan u,  u = (t − c_k)/(1 + t·c_k) ∈ [0, 1/16),
// atan u by its odd Taylor series to u¹⁵ (truncation < u¹⁷/17 ≈ 3e-21·u; Estrin evaluation),
// atan c_k from a table
// (correctly rounded values); both terms are ≥ 0, so nothing cancels. Error ≤ 2 ulp (the test
// checks 10⁶ random pairs and the table nodes).
// Doubles only (the Jet-templated rotation.hpp functions keep std::atan2).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "fusegraph/math/rotation.hpp"

namespace fusegraph::fast_math {

namespace detail {
inline constexpr double kAtanSixteenths[17] = {0x0.0p+0,
                                               0x1.ff55bb72cfdeap-5,
                                               0x1.fd5ba9aac2f6ep-4,
                                               0x1.7b97b4bce5b02p-3,
                                               0x1.f5b75f92c80ddp-3,
                                               0x1.362773707ebccp-2,
                                               0x1.6f61941e4def1p-2,
                                               0x1.a64eec3cc23fdp-2,
                                               0x1.dac670561bb4fp-2,
                                               0x1.0657e94db30d0p-1,
                                               0x1.1e00babdefeb4p-1,
                                               0x1.345f01cce37bbp-1,
                                               0x1.4978fa3269ee1p-1,
                                               0x1.5d58987169b18p-1,
                                               0x1.700a7c5784634p-1,
                                               0x1.819d0b7158a4dp-1,
                                               0x1.921fb54442d18p-1};  // atan(k/16), k = 0..16
inline constexpr double kHalfPiHi = 0x1.921fb54442d18p+0;              // π/2 = hi + lo
inline constexpr double kHalfPiLo = 6.123233995736766e-17;
inline constexpr double kPiHi = 0x1.921fb54442d18p+1;  // π = hi + lo
inline constexpr double kPiLo = 1.2246467991473532e-16;
}  // namespace detail

/// atan2(y, x) in [−π, π], within 2 ulp of std::atan2 (which handles the special values).
inline double atan2(double y, double x) {
  const double ax = std::abs(x), ay = std::abs(y);
  const bool swap = ay > ax;
  const double num = swap ? ax : ay, den = swap ? ay : ax;
  // NaN, ±∞, zeros and ratios below 2⁻⁵⁰⁰ (no underflow in the series): the library.
  if (!(num > 0x1p-500 * den) || !(den < HUGE_VAL)) return std::atan2(y, x);
  const double t = num / den;                // [0, 1]
  const int k = static_cast<int>(t * 16.0);  // c = k/16 ≤ t: no cancellation below
  const double c = k * (1.0 / 16.0);
  // u ∈ [0, 1/16); t − c is exact (Sterbenz). k = 0 (the filters' small angles) needs no
  // second division.
  const double u = k == 0 ? t : (t - c) / (1.0 + t * c);
  // atan u = u + u³·P(u²), P(z) = −1/3 + z/5 − z²/7 + … − z⁶/15, by Estrin's scheme: a few
  // independent products instead of one long Horner chain (latency, not instruction count).
  const double z = u * u, z2 = z * z, z4 = z2 * z2;
  const double p = (-1.0 / 3.0 + z * (1.0 / 5.0)) + z2 * (-1.0 / 7.0 + z * (1.0 / 9.0)) +
                   z4 * ((-1.0 / 11.0 + z * (1.0 / 13.0)) + z2 * (-1.0 / 15.0));
  const double series = u + (u * z) * p;
  double a = detail::kAtanSixteenths[k] + series;  // atan(t) ∈ [0, π/4]
  if (swap) a = (detail::kHalfPiHi - a) + detail::kHalfPiLo;
  if (x < 0.0) a = (detail::kPiHi - a) + detail::kPiLo;
  return std::signbit(y) ? -a : a;
}

/// rotation::matrix_to_euler with fast_math::atan2 (same gimbal-lock rule).
inline Eigen::Vector3d matrix_to_euler(const Eigen::Matrix3d& r) {
  const double cos_pitch = std::sqrt(r(0, 0) * r(0, 0) + r(1, 0) * r(1, 0));
  const double pitch = fast_math::atan2(-r(2, 0), cos_pitch);
  if (cos_pitch < 1e-12) return {fast_math::atan2(-r(1, 2), r(1, 1)), pitch, 0.0};
  return {fast_math::atan2(r(2, 1), r(2, 2)), pitch, fast_math::atan2(r(1, 0), r(0, 0))};
}

/// The five entries of R(q) (sensor→world) that the ZYX angles need: r00, r10 (yaw) and the last
/// row r20, r21, r22 (roll, pitch). Same arithmetic as Eigen's toRotationMatrix (bit-equal).
struct ZyxEntries {
  double r00, r10, r20, r21, r22;
};
inline ZyxEntries zyx_entries(const Eigen::Quaterniond& q) {
  const double tx = 2.0 * q.x(), ty = 2.0 * q.y(), tz = 2.0 * q.z();
  return {1.0 - (ty * q.y() + tz * q.z()), ty * q.x() + tz * q.w(), tz * q.x() - ty * q.w(),
          tz * q.y() + tx * q.w(), 1.0 - (tx * q.x() + ty * q.y())};
}

/// matrix_to_euler(q.toRotationMatrix()) from the five entries (the gimbal-lock case rebuilds R).
inline Eigen::Vector3d euler_from_entries(const ZyxEntries& r, const Eigen::Quaterniond& q) {
  const double cos_pitch = std::sqrt(r.r00 * r.r00 + r.r10 * r.r10);
  if (cos_pitch < 1e-12) return matrix_to_euler(q.toRotationMatrix());
  return {fast_math::atan2(r.r21, r.r22), fast_math::atan2(-r.r20, cos_pitch),
          fast_math::atan2(r.r10, r.r00)};
}

/// sin and cos of the ZYX roll and (unclamped) pitch from the last row of R, which is unit to
/// rounding when R comes from a unit quaternion: s2 = −r20 and c2 = √(r21² + r22²) with no
/// renormalisation, s1, c1 = (r21, r22)/c2, and 1/c2 (for E and J). The square root and the one
/// division, of c2², run side by side (1/c2 = c2·(1/c2²)) rather than one after the other: this
/// is on the filter's latency chain. False at gimbal lock (c2 < 1e-12), where roll is not defined
/// by the row.
inline bool roll_pitch_sincos(const ZyxEntries& r, rotation::RollPitchTrig<double>* t,
                              double* inv_c2) {
  const double c2_sq = r.r21 * r.r21 + r.r22 * r.r22;
  if (!(c2_sq >= 1e-24)) return false;
  const double c2 = std::sqrt(c2_sq), inv_c2_sq = 1.0 / c2_sq;
  const double inv = c2 * inv_c2_sq;
  *t = {r.r21 * inv, r.r22 * inv, -r.r20, c2};
  *inv_c2 = inv;
  return true;
}

/// The pitch of t clamped to ±kMaxPitch, like rotation::clamp_pitch (E, E⁻¹ and J use it);
/// `inv_c2` (1/cos θ2) follows.
inline rotation::RollPitchTrig<double> clamp_pitch(rotation::RollPitchTrig<double> t,
                                                   double* inv_c2 = nullptr) {
  // sin and cos of kMaxPitch (89°) as libm rounds them (fast_math_test checks the values).
  constexpr double s_max = 0x1.ffec097f5af8ap-1, c_max = 0x1.1df0b2b89dcf7p-6;
  if (t.c2 < c_max) {
    t.s2 = t.s2 < 0.0 ? -s_max : s_max;
    t.c2 = c_max;
    if (inv_c2) *inv_c2 = 1.0 / c_max;
  }
  return t;
}

/// rotation::roll_pitch_trig(R) from the last row of R(q) (|q| = 1 to rounding): one square root
/// and one division; the gimbal-lock case (cos θ2 ≈ 0) defers to rotation::.
inline rotation::RollPitchTrig<double> roll_pitch_trig(const ZyxEntries& r,
                                                       const Eigen::Quaterniond& q) {
  rotation::RollPitchTrig<double> t;
  double inv_c2;
  if (!roll_pitch_sincos(r, &t, &inv_c2)) return rotation::roll_pitch_trig(q.toRotationMatrix());
  return clamp_pitch(t);
}

/// The accelerometer tilt of f (ALGORITHM §1.3) minus the ZYX roll and pitch of R, wrapped to
/// [−π, π], without forming either pair of angles: for angles a = atan2(y_a, x_a) and
/// b = atan2(y_b, x_b), a − b = atan2(y_a x_b − x_a y_b, x_a x_b + y_a y_b). Roll: (f_y, f_z)
/// against (r21, r22); pitch: (−f_x, √(f_y² + f_z²)) against (sin θ2, cos θ2) = (t.s2, t.c2), the
/// unclamped pitch of R from roll_pitch_sincos. One atan2 per axis instead of two, and for a small
/// difference the most accurate form. False (nothing written) when the tilt's roll is undefined
/// (f_y = f_z = 0); R must not be at gimbal lock (roll_pitch_sincos returned true). Scalar
/// outputs (see store_renormalized on store forwarding).
inline bool tilt_minus_roll_pitch(const Eigen::Vector3d& f, const ZyxEntries& r,
                                  const rotation::RollPitchTrig<double>& t, double* roll,
                                  double* pitch) {
  const double rho = std::sqrt(f[1] * f[1] + f[2] * f[2]);
  if (!(rho > 0.0)) return false;
  *roll = fast_math::atan2(f[1] * r.r22 - f[2] * r.r21, f[2] * r.r22 + f[1] * r.r21);
  *pitch = fast_math::atan2(-f[0] * t.c2 - rho * t.s2, rho * t.c2 - f[0] * t.s2);
  return true;
}

/// rotation::tilt_from_specific_force with fast_math::atan2 (ALGORITHM §1.3).
inline Eigen::Vector2d tilt_from_specific_force(const Eigen::Vector3d& f) {
  return {fast_math::atan2(f[1], f[2]),
          fast_math::atan2(-f[0], std::sqrt(f[1] * f[1] + f[2] * f[2]))};
}

/// 1/|q| for |q|² = n2 ≈ 1: one Newton step of 1/√n at 1, (3 − n2)/2 (error O((n2 − 1)²));
/// further from 1 (never for the filters' products of unit quaternions) the exact value.
inline double inverse_norm(double n2) {
  return std::abs(n2 - 1.0) > 1e-8 ? 1.0 / std::sqrt(n2) : 0.5 * (3.0 - n2);
}

/// (w, x, y, z)/|(w, x, y, z)| stored into q, for a product of unit quaternions (unit to
/// rounding): one Newton step of 1/√n at n = |v|² ≈ 1, v·(3 − n)/2, leaves |v|² − 1 = O(ε²) —
/// three dependent multiplies on the filter's latency chain instead of a square root and a
/// division. Further from 1 (not seen from the callers, checked anyway) it divides. Scalar
/// stores only: the filters read q back component by component, and a vector load of
/// separately stored scalars would stall on store forwarding.
inline void store_renormalized(double w, double x, double y, double z, Eigen::Quaterniond* q) {
  const double s = inverse_norm((w * w + x * x) + (y * y + z * z));
  q->w() = w * s;
  q->x() = x * s;
  q->y() = y * s;
  q->z() = z * s;
}

/// rotation::propagate_attitude (q ⊗ exp(ω·dt), renormalised) without libm for the rotation
/// angles of one sample: for |ω·dt| < 0.1 rad (20 rad/s at 200 Hz) cos(φ/2) and sin(φ/2)/φ come
/// from their Taylor series to φ¹⁰ (truncation < (φ/2)¹²/12! < 5e-25), evaluated by Estrin's
/// scheme (three levels instead of a five-deep Horner chain: this is the filter's latency
/// chain); larger angles use rotation::. The renormalisation factor 1/|q| is taken from the
/// input q, beside the product rather than after it (exp(φ) is unit to rounding, so the result
/// is too: |q ⊗ e|·(1/|q|) = |e|).
inline void propagate_attitude_in_place(Eigen::Quaterniond* q, const Eigen::Vector3d& omega,
                                        double dt) {
  const double px = omega[0] * dt, py = omega[1] * dt, pz = omega[2] * dt;
  const double angle2 = px * px + py * py + pz * pz;
  if (!(angle2 < 0.01)) {
    *q = rotation::propagate_attitude<double>(*q, omega, dt);
    return;
  }
  const double h = 0.25 * angle2, h2 = h * h, h4 = h2 * h2;  // powers of (φ/2)²
  // cos(φ/2) = Σ (−h)ⁿ/(2n)!,  sin(φ/2)/φ = ½ Σ (−h)ⁿ/(2n + 1)!   (n = 0..5)
  constexpr double c2 = 1.0 / 2, c4 = 1.0 / 24, c6 = 1.0 / 720, c8 = 1.0 / 40320,
                   c10 = 1.0 / 3628800;
  constexpr double s3 = 1.0 / 6, s5 = 1.0 / 120, s7 = 1.0 / 5040, s9 = 1.0 / 362880,
                   s11 = 1.0 / 39916800;
  const double w = ((1.0 - h * c2) + h2 * (c4 - h * c6)) + h4 * (c8 - h * c10);
  const double k = 0.5 * (((1.0 - h * s3) + h2 * (s5 - h * s7)) + h4 * (s9 - h * s11));
  const double x = k * px, y = k * py, z = k * pz;
  const double qw = q->w(), qx = q->x(), qy = q->y(), qz = q->z();
  const double s = inverse_norm((qw * qw + qx * qx) + (qy * qy + qz * qz));
  // q ⊗ (w, x, y, z)·(1/|q|), the Hamilton product written out; scalar stores (see
  // store_renormalized).
  q->w() = (qw * w - qx * x - qy * y - qz * z) * s;
  q->x() = (qw * x + qx * w + qy * z - qz * y) * s;
  q->y() = (qw * y - qx * z + qy * w + qz * x) * s;
  q->z() = (qw * z + qx * y - qy * x + qz * w) * s;
}

/// The same, returning the propagated attitude.
inline Eigen::Quaterniond propagate_attitude(const Eigen::Quaterniond& q,
                                             const Eigen::Vector3d& omega, double dt) {
  Eigen::Quaterniond out = q;
  propagate_attitude_in_place(&out, omega, dt);
  return out;
}

}  // namespace fusegraph::fast_math
