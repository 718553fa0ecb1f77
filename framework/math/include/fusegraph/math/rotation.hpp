// Rotations, Euler-angle kinematics and accelerometer tilt (ALGORITHM §1).
//
// Conventions (ALGORITHM §1.1, DESIGN "Frames and units"), used by every function here:
//   - World frame ENU (z up). Orientation = rotation sensor→world: v_world = R · v_sensor.
//   - Euler angles θ = [θ1 roll, θ2 pitch, θ3 yaw] (rad), ZYX sequence:
//       R(θ) = Rz(θ3) · Ry(θ2) · Rx(θ1).
//   - Quaternions: Eigen::Quaternion underneath (its storage is x, y, z, w!). Ports and files
//     always carry them w first: [w, x, y, z]; use to_wxyz()/from_wxyz() at that boundary. The
//     quaternion q and −q are the same rotation; to_wxyz() returns the one with w ≥ 0.
//   - The accelerometer reads specific force: at rest f = Rᵀ·[0, 0, g]ᵀ = g·u(θ) with
//     u(θ) = [−sinθ2, sinθ1·cosθ2, cosθ1·cosθ2]ᵀ (ALGORITHM §1.3).
//   - Gyro rates ω are body (sensor-frame) rates: Ṙ = R·[ω]×, q̇ = ½ q ⊗ [0, ω].
//
// Singularity (ALGORITHM §9): E(θ), E⁻¹(θ) and the tilt Jacobian J(θ̄) use the pitch clamped to
// |θ2| ≤ kMaxPitch = 89°, so they stay finite at gimbal lock (E has 1/cosθ2 entries). E and E⁻¹
// clamp identically, so E·E⁻¹ = I holds for every input. Beyond 89° the Euler-rate model is
// simply held at its 89° value; exact attitude propagation (propagate_attitude) has no
// singularity and is the recommended integrator (ALGORITHM §1.2, §13.2).
//
// Every function is a template on the scalar type so that EKF models can call them with
// ceres::Jet (automatic differentiation). Only std:: math is used, via ADL-friendly
// `using std::sin;` so that Jet overloads are found. Fixed-size Eigen types only; no allocation.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

namespace fusegraph::rotation {

template <typename T>
using Vec2 = Eigen::Matrix<T, 2, 1>;
template <typename T>
using Vec3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Vec4 = Eigen::Matrix<T, 4, 1>;
template <typename T>
using Mat3 = Eigen::Matrix<T, 3, 3>;

/// Pitch limit used inside E, E⁻¹ and J (ALGORITHM §9): 89° in rad.
inline constexpr double kMaxPitch = 89.0 * std::numbers::pi / 180.0;

/// θ2 clamped to [−kMaxPitch, kMaxPitch] (works for Jets: compares the value part).
template <typename T>
T clamp_pitch(const T& pitch) {
  if (pitch > T(kMaxPitch)) return T(kMaxPitch);
  if (pitch < T(-kMaxPitch)) return T(-kMaxPitch);
  return pitch;
}

/// Angle wrapped to (−π, π].
inline double wrap_angle(double a) {
  constexpr double kPi = std::numbers::pi;
  if (!std::isfinite(a)) return a;
  double w = std::remainder(a, 2.0 * kPi);  // in [−π, π]
  if (w <= -kPi) w += 2.0 * kPi;
  return w;
}

/// R(θ) = Rz(θ3)·Ry(θ2)·Rx(θ1), the sensor→world rotation of ZYX Euler angles (ALGORITHM §1.1).
template <typename T>
Mat3<T> euler_to_matrix(const Vec3<T>& e) {
  using std::cos;
  using std::sin;
  const T c1 = cos(e[0]), s1 = sin(e[0]);
  const T c2 = cos(e[1]), s2 = sin(e[1]);
  const T c3 = cos(e[2]), s3 = sin(e[2]);
  Mat3<T> r;
  r << c3 * c2, c3 * s2 * s1 - s3 * c1, c3 * s2 * c1 + s3 * s1,  //
      s3 * c2, s3 * s2 * s1 + c3 * c1, s3 * s2 * c1 - c3 * s1,   //
      -s2, c2 * s1, c2 * c1;
  return r;
}

/// ZYX Euler angles of a rotation matrix; pitch in [−π/2, π/2], roll and yaw in (−π, π].
/// At gimbal lock (|θ2| = π/2) roll and yaw are not separable: roll is set from the remaining
/// rotation and yaw = 0.
template <typename T>
Vec3<T> matrix_to_euler(const Mat3<T>& r) {
  using std::atan2;
  using std::sqrt;
  const T cos_pitch = sqrt(r(0, 0) * r(0, 0) + r(1, 0) * r(1, 0));
  const T pitch = atan2(-r(2, 0), cos_pitch);
  if (cos_pitch < T(1e-12)) {
    // Gimbal lock: R = Ry(±π/2)·Rx(θ1 ∓ θ3); the whole roll/yaw rotation goes into roll.
    return Vec3<T>(atan2(-r(1, 2), r(1, 1)), pitch, T(0));
  }
  return Vec3<T>(atan2(r(2, 1), r(2, 2)), pitch, atan2(r(1, 0), r(0, 0)));
}

/// Quaternion of ZYX Euler angles: q = qz(θ3) ⊗ qy(θ2) ⊗ qx(θ1), normalised, w ≥ 0.
template <typename T>
Eigen::Quaternion<T> euler_to_quaternion(const Vec3<T>& e) {
  using std::cos;
  using std::sin;
  const T c1 = cos(e[0] / T(2)), s1 = sin(e[0] / T(2));
  const T c2 = cos(e[1] / T(2)), s2 = sin(e[1] / T(2));
  const T c3 = cos(e[2] / T(2)), s3 = sin(e[2] / T(2));
  Eigen::Quaternion<T> q(c3 * c2 * c1 + s3 * s2 * s1,   // w
                         c3 * c2 * s1 - s3 * s2 * c1,   // x
                         c3 * s2 * c1 + s3 * c2 * s1,   // y
                         s3 * c2 * c1 - c3 * s2 * s1);  // z
  if (q.w() < T(0)) q.coeffs() = -q.coeffs();
  return q;
}

/// ZYX Euler angles of a unit quaternion (through its rotation matrix).
template <typename T>
Vec3<T> quaternion_to_euler(const Eigen::Quaternion<T>& q) {
  return matrix_to_euler<T>(q.toRotationMatrix());
}

/// [w, x, y, z] for ports and files, with the sign chosen so that w ≥ 0.
template <typename T>
Vec4<T> to_wxyz(const Eigen::Quaternion<T>& q) {
  const T sign = q.w() < T(0) ? T(-1) : T(1);
  return Vec4<T>(sign * q.w(), sign * q.x(), sign * q.y(), sign * q.z());
}

/// Quaternion from [w, x, y, z] (not normalised; see normalize_checked).
template <typename T>
Eigen::Quaternion<T> from_wxyz(const Vec4<T>& v) {
  return Eigen::Quaternion<T>(v[0], v[1], v[2], v[3]);
}

/// Normalises q in place. Returns false (q untouched) when its norm is not finite or is below
/// `min_norm` — a quaternion that cannot be a rotation. Invariant after true: |q| = 1.
inline bool normalize_checked(Eigen::Quaterniond& q, double min_norm = 1e-12) {
  const double n = q.norm();
  if (!std::isfinite(n) || n < min_norm) return false;
  q.coeffs() /= n;
  return true;
}

/// True when |‖q‖ − 1| ≤ tol.
inline bool is_unit(const Eigen::Quaterniond& q, double tol = 1e-9) {
  return std::abs(q.norm() - 1.0) <= tol;
}

/// exp of the rotation vector φ (axis·angle, rad): [cos(|φ|/2), sin(|φ|/2)·φ/|φ|], with a Taylor
/// series below |φ| = 1e-4 so that φ → 0 stays exact and Jet-differentiable. Unit by construction.
template <typename T>
Eigen::Quaternion<T> quaternion_exp(const Vec3<T>& phi) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T angle2 = phi.squaredNorm();
  T w, k;  // q = [w, k·φ]
  if (angle2 < T(1e-8)) {
    w = T(1) - angle2 / T(8) + angle2 * angle2 / T(384);
    k = T(0.5) - angle2 / T(48) + angle2 * angle2 / T(3840);
  } else {
    const T angle = sqrt(angle2);
    w = cos(angle / T(2));
    k = sin(angle / T(2)) / angle;
  }
  return Eigen::Quaternion<T>(w, k * phi[0], k * phi[1], k * phi[2]);
}

/// Exact attitude propagation over one sample with a constant body rate ω (rad/s) for T seconds:
/// q⁺ = q ⊗ exp(ω·T) (i.e. the unit quaternion [cos(|ω|T/2), sin(|ω|T/2)·ω/|ω|])
/// (ALGORITHM §1.2, §13.2). The result is renormalised to keep |q| = 1 over long runs.
template <typename T>
Eigen::Quaternion<T> propagate_attitude(const Eigen::Quaternion<T>& q, const Vec3<T>& omega,
                                        double dt) {
  Eigen::Quaternion<T> out = q * quaternion_exp<T>(Vec3<T>(omega * T(dt)));
  out.coeffs() /= out.coeffs().norm();
  return out;
}

/// sin and cos of the roll θ1 and of the pitch θ2 clamped to ±kMaxPitch: all the trigonometry
/// that E(θ), E⁻¹(θ) and J(θ̄) need. Filters compute it once per step (from the Euler angles, or
/// from a rotation matrix with no trigonometric call at all) and build E, E⁻¹ and J from it.
template <typename T>
struct RollPitchTrig {
  T s1, c1, s2, c2;
};

/// RollPitchTrig of Euler angles (pitch clamped to kMaxPitch).
template <typename T>
RollPitchTrig<T> roll_pitch_trig(const Vec3<T>& e) {
  using std::cos;
  using std::sin;
  const T p = clamp_pitch(e[1]);
  return {sin(e[0]), cos(e[0]), sin(p), cos(p)};
}

/// RollPitchTrig of the ZYX angles of a sensor→world rotation matrix, from its last row
/// [−sinθ2, cosθ2·sinθ1, cosθ2·cosθ1] (no trigonometric call, except at gimbal lock where roll
/// follows matrix_to_euler). Equals roll_pitch_trig(matrix_to_euler(r)) to rounding.
inline RollPitchTrig<double> roll_pitch_trig(const Mat3<double>& r) {
  const double c2_abs = std::sqrt(r(2, 1) * r(2, 1) + r(2, 2) * r(2, 2));
  double s1, c1;
  if (c2_abs < 1e-12) {
    const double roll = std::atan2(-r(1, 2), r(1, 1));
    s1 = std::sin(roll);
    c1 = std::cos(roll);
  } else {
    s1 = r(2, 1) / c2_abs;
    c1 = r(2, 2) / c2_abs;
  }
  const double n = std::sqrt(r(2, 0) * r(2, 0) + c2_abs * c2_abs);
  double s2 = -r(2, 0) / n, c2 = c2_abs / n;
  static const double s_max = std::sin(kMaxPitch), c_max = std::cos(kMaxPitch);
  if (c2 < c_max) {  // |θ2| > kMaxPitch: clamp like clamp_pitch
    s2 = s2 < 0.0 ? -s_max : s_max;
    c2 = c_max;
  }
  return {s1, c1, s2, c2};
}

/// E(θ) from RollPitchTrig and 1/cos θ2 (a filter that already has it needs no division).
template <typename T>
Mat3<T> euler_rate_matrix(const RollPitchTrig<T>& t, const T& inv_c2) {
  const T t2 = t.s2 * inv_c2;
  Mat3<T> m;
  m << T(1), t.s1 * t2, t.c1 * t2,  //
      T(0), t.c1, -t.s1,            //
      T(0), t.s1 * inv_c2, t.c1 * inv_c2;
  return m;
}

/// E(θ) from RollPitchTrig (ALGORITHM §1.2): one division.
template <typename T>
Mat3<T> euler_rate_matrix(const RollPitchTrig<T>& t) {
  return euler_rate_matrix<T>(t, T(1) / t.c2);
}

/// E(θ)⁻¹ from RollPitchTrig (ALGORITHM §1.2).
template <typename T>
Mat3<T> euler_rate_matrix_inverse(const RollPitchTrig<T>& t) {
  Mat3<T> m;
  m << T(1), T(0), -t.s2,       //
      T(0), t.c1, t.s1 * t.c2,  //
      T(0), -t.s1, t.c1 * t.c2;
  return m;
}

/// Euler-rate matrix E(θ): θ̇ = E(θ)·ω_b (ALGORITHM §1.2), pitch clamped to kMaxPitch.
template <typename T>
Mat3<T> euler_rate_matrix(const Vec3<T>& e) {
  return euler_rate_matrix<T>(roll_pitch_trig<T>(e));
}

/// E(θ)⁻¹: ω_b = E⁻¹·θ̇ (ALGORITHM §1.2), the same pitch clamp as euler_rate_matrix.
template <typename T>
Mat3<T> euler_rate_matrix_inverse(const Vec3<T>& e) {
  return euler_rate_matrix_inverse<T>(roll_pitch_trig<T>(e));
}

/// E_12(θ): the roll and pitch rows of E (ALGORITHM §1.2).
template <typename T>
Eigen::Matrix<T, 2, 3> euler_rate_rows_12(const Vec3<T>& e) {
  return euler_rate_matrix<T>(e).template topRows<2>();
}

/// E_3(θ): the yaw row of E (ALGORITHM §1.2).
template <typename T>
Eigen::Matrix<T, 1, 3> euler_rate_row_3(const Vec3<T>& e) {
  return euler_rate_matrix<T>(e).template bottomRows<1>();
}

/// u(θ) = Rᵀ·e_z = [−sinθ2, sinθ1·cosθ2, cosθ1·cosθ2]ᵀ: the "up" direction in the sensor frame;
/// a resting accelerometer reads g·u(θ) (ALGORITHM §1.3). Depends on roll and pitch only.
template <typename T>
Vec3<T> gravity_direction(const Vec3<T>& e) {
  using std::cos;
  using std::sin;
  const T c2 = cos(e[1]);
  return Vec3<T>(-sin(e[1]), sin(e[0]) * c2, cos(e[0]) * c2);
}

/// Tilt [θ_a1, θ_a2] from specific force f (any positive scale), quadrant-safe (ALGORITHM §1.3):
///   θ_a1 = atan2(f2, f3),  θ_a2 = atan2(−f1, √(f2² + f3²)).
/// Inverse of gravity_direction: tilt(g·u(θ)) = (θ1, θ2) for |θ2| < π/2, |θ1| < π.
template <typename T>
Vec2<T> tilt_from_specific_force(const Vec3<T>& f) {
  using std::atan2;
  using std::sqrt;
  return Vec2<T>(atan2(f[1], f[2]), atan2(-f[0], sqrt(f[1] * f[1] + f[2] * f[2])));
}

/// J(θ̄) = ∂[θ_a1, θ_a2]/∂f at f = g·u(θ̄) (ALGORITHM §1.3), pitch clamped to kMaxPitch:
///   [ 0          cosθ1/(g cosθ2)    −sinθ1/(g cosθ2) ]
///   [ −cosθ2/g   −sinθ2 sinθ1/g     −sinθ2 cosθ1/g   ]
/// Used for the tilt covariance R_tilt = J Σ_a Jᵀ.
/// With 1/cos θ2 given (no division but 1/g).
template <typename T>
Eigen::Matrix<T, 2, 3> tilt_jacobian(const RollPitchTrig<T>& t, const T& inv_c2, double gravity) {
  const double inv_g = 1.0 / gravity;
  const T inv_gc2 = T(inv_g) * inv_c2;
  Eigen::Matrix<T, 2, 3> j;
  j << T(0), t.c1 * inv_gc2, -t.s1 * inv_gc2,  //
      -t.c2 * inv_g, -t.s2 * t.s1 * inv_g, -t.s2 * t.c1 * inv_g;
  return j;
}

template <typename T>
Eigen::Matrix<T, 2, 3> tilt_jacobian(const RollPitchTrig<T>& t, double gravity) {
  return tilt_jacobian<T>(t, T(1) / t.c2, gravity);
}

/// J(θ̄) from Euler angles (see above).
template <typename T>
Eigen::Matrix<T, 2, 3> tilt_jacobian(const Vec3<T>& e, double gravity) {
  return tilt_jacobian<T>(roll_pitch_trig<T>(e), gravity);
}

/// Skew-symmetric cross-product matrix: [v]× w = v × w.
template <typename T>
Mat3<T> skew(const Vec3<T>& v) {
  Mat3<T> m;
  m << T(0), -v[2], v[1],  //
      v[2], T(0), -v[0],   //
      -v[1], v[0], T(0);
  return m;
}

}  // namespace fusegraph::rotation
