// ErrorCovariance: the 7×7 covariance of AttitudeFilter's error state δx = [δv (2), ε (2), δb (3)]
// kept as its six distinct blocks, with the three operations the filter needs written for the
// structure of its matrices (eqs. (2)-(4) of attitude_filter.hpp):
//
//   propagate    P ← F P Fᵀ + Q,  F = [[I, D, E], [0, I, C], [0, 0, I]], for one sample
//                D = G·dt (G = [[0, g], [−g, 0]]), C = −R_xy·dt, E = ½·D·C, or the product of
//                several (the same family: the filter propagates P once per correction)
//   condition    P ← P − P Hᵀ S⁻¹ H P for H selecting δv (the pseudo-velocity) or δb (rest)
//
// Written out, F P Fᵀ needs ≈ 90 multiplications instead of the 2·7³ of dense products: with
// W = C P_bb, V = C P_be and D applied as a swap with signs,
//   X_vv = P_vv + D P_ev + E P_bv    X_ve = P_ve + D P_ee + E P_be    X_vb = P_vb + D P_eb + E P_bb
//   P'_vv = X_vv + X_ve Dᵀ + X_vb Eᵀ       P'_ve = X_ve + X_vb Cᵀ      P'_vb = X_vb
//   P'_ee = P_ee + V + Vᵀ + W Cᵀ           P'_eb = P_eb + W            P'_bb = P_bb
// (tests/plugins/attitude/attitude_error_covariance_test.cc checks it against the dense product).
// Invariant: the stored blocks are those of a symmetric matrix (vv, ee, bb symmetric).
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>

namespace fusegraph::attitude {

class ErrorCovariance {
 public:
  using Matrix23 = Eigen::Matrix<double, 2, 3>;
  using Matrix7 = Eigen::Matrix<double, 7, 7>;

  void set_zero() {
    vv.setZero();
    ve.setZero();
    ee.setZero();
    vb.setZero();
    eb.setZero();
    bb.setZero();
  }

  /// The error-state transition over one or several samples, F = [[I, D, E], [0, I, C], [0, 0, I]]
  /// with D = d·[[0, 1], [−1, 0]]. Such matrices compose within the family, so the filter
  /// accumulates the samples between two corrections and propagates P once (eq. 2).
  struct Transition {
    double d = 0.0;  // g·Σdt
    Matrix23 c = Matrix23::Zero(), e = Matrix23::Zero();
    /// Appends one sample (F ← F_k F): C_k = −dt·R_xy, D_k = g·dt, E_k = ½ D_k C_k.
    void append(double dt, double gravity, const Matrix23& r_xy) {
      const Matrix23 c_k = -dt * r_xy;
      const double d_k = gravity * dt;
      e += apply_d(c + 0.5 * c_k, d_k);  // E ← E + D_k C + E_k
      c += c_k;
      d += d_k;
    }
  };

  /// P ← F P Fᵀ.
  void propagate(const Transition& f) {
    const Matrix23& c = f.c;
    const Matrix23& e = f.e;
    const double d = f.d;
    const Matrix23 w = c * bb;                     // C P_bb
    const Eigen::Matrix2d v = c * eb.transpose();  // C P_be
    const Eigen::Matrix2d x_vv = vv + apply_d(ve.transpose(), d) + e * vb.transpose();
    const Eigen::Matrix2d x_ve = ve + apply_d(ee, d) + e * eb.transpose();
    const Matrix23 x_vb = vb + apply_d(eb, d) + e * bb;
    const Eigen::Matrix2d x_vb_ct = x_vb * c.transpose();
    vv = x_vv + apply_d(x_ve.transpose(), d).transpose() + x_vb * e.transpose();
    vv(1, 0) = vv(0, 1) = 0.5 * (vv(0, 1) + vv(1, 0));
    ve = x_ve + x_vb_ct;
    vb = x_vb;
    ee += v + v.transpose() + w * c.transpose();
    ee(1, 0) = ee(0, 1) = 0.5 * (ee(0, 1) + ee(1, 0));
    eb += w;
  }

  /// The process noise of an interval of T seconds: white tilt noise of density q_tilt, seen
  /// through the double integrator (Q_ee = qT, Q_ve = ½·D·qT with D = g·T, Q_vv = g²qT³/3 I),
  /// and the bias random walk (Q_bb = q_b T); each variance grows only while below its cap.
  void add_process_noise(double t, double gravity, double q_tilt, double tilt_cap, double q_bias,
                         double bias_cap) {
    if (ee(0, 0) < tilt_cap && ee(1, 1) < tilt_cap) {
      const double qt = q_tilt * t, gt = gravity * t;
      ee(0, 0) += qt;
      ee(1, 1) += qt;
      ve(0, 1) += 0.5 * gt * qt;
      ve(1, 0) -= 0.5 * gt * qt;
      vv.diagonal().array() += gt * gt * qt / 3.0;
    }
    for (int i = 0; i < 3; ++i) {
      if (bb(i, i) < bias_cap) bb(i, i) += q_bias * t;
    }
  }

  /// Conditions on a measurement of δv with noise `noise` (variance, both axes): returns the
  /// gains K_v, K_e, K_b (δx̂ = K·z) and S = P_vv + R; P ← P − P_·v S⁻¹ P_v·.
  struct VelocityGain {
    Eigen::Matrix2d v, e;
    Matrix23 b_t;  // K_b transposed (2×3)
    Eigen::Matrix2d s, s_inv;
  };
  VelocityGain condition_on_velocity(double noise) {
    VelocityGain k;
    k.s = vv;
    k.s.diagonal().array() += noise;
    k.s_inv = k.s.inverse();
    const Eigen::Matrix2d pev = ve.transpose();
    k.v = vv * k.s_inv;
    k.e = pev * k.s_inv;
    k.b_t = k.s_inv * vb;  // (P_bv S⁻¹)ᵀ = S⁻¹ P_vb (S symmetric)
    // P_ij −= P_iv S⁻¹ P_vj  =  K_i P_vj
    const Matrix23 vb0 = vb, eb_minus = k.e * vb0;
    bb -= vb0.transpose() * k.b_t;
    eb -= eb_minus;
    vb -= k.v * vb0;
    ee -= k.e * ve;
    ve -= k.v * ve;
    vv -= k.v * vv;
    symmetrize();
    return k;
  }

  /// Conditions on a measurement z = −δb + n (noise variance per axis): returns K (7×3, δx̂ =
  /// K·z); P ← P − P_·b S⁻¹ P_b·, S = P_bb + R.
  Eigen::Matrix<double, 7, 3> condition_on_bias(double noise) {
    Eigen::Matrix3d s = bb;
    s.diagonal().array() += noise;
    const Eigen::Matrix3d s_inv = s.inverse();
    const Matrix23 a_v = vb * s_inv, a_e = eb * s_inv;  // P_·b S⁻¹ rows
    const Eigen::Matrix3d a_b = bb * s_inv;
    Eigen::Matrix<double, 7, 3> k;
    k << -a_v, -a_e, -a_b;  // H = [0 0 −I]: K = P Hᵀ S⁻¹ = −P_·b S⁻¹
    const Matrix23 vb0 = vb, eb0 = eb;
    const Eigen::Matrix3d bb0 = bb;
    vv -= a_v * vb0.transpose();
    ve -= a_v * eb0.transpose();
    vb -= a_v * bb0;
    ee -= a_e * eb0.transpose();
    eb -= a_e * bb0;
    bb -= a_b * bb0;
    symmetrize();
    return k;
  }

  /// The full symmetric 7×7 matrix (for tests and outputs).
  Matrix7 full() const {
    Matrix7 p;
    p << vv, ve, vb, ve.transpose(), ee, eb, vb.transpose(), eb.transpose(), bb;
    return p;
  }
  bool all_finite() const {
    return vv.allFinite() && ve.allFinite() && ee.allFinite() && vb.allFinite() && eb.allFinite() &&
           bb.allFinite();
  }

  Eigen::Matrix2d vv = Eigen::Matrix2d::Zero(), ve = Eigen::Matrix2d::Zero(),
                  ee = Eigen::Matrix2d::Zero();
  Matrix23 vb = Matrix23::Zero(), eb = Matrix23::Zero();
  Eigen::Matrix3d bb = Eigen::Matrix3d::Zero();

 private:
  /// D·M for D = [[0, d], [−d, 0]]: rows (d·M₁, −d·M₀).
  template <class Derived>
  static Eigen::Matrix<double, 2, Derived::ColsAtCompileTime> apply_d(
      const Eigen::MatrixBase<Derived>& m, double d) {
    Eigen::Matrix<double, 2, Derived::ColsAtCompileTime> out;
    out.row(0) = d * m.row(1);
    out.row(1) = -d * m.row(0);
    return out;
  }
  void symmetrize() {
    vv(1, 0) = vv(0, 1) = 0.5 * (vv(0, 1) + vv(1, 0));
    ee(1, 0) = ee(0, 1) = 0.5 * (ee(0, 1) + ee(1, 0));
    bb = (0.5 * (bb + bb.transpose())).eval();
  }
};

}  // namespace fusegraph::attitude
