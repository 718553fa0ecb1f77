// F1 gravity monitor, ALGORITHM §5.3 (see gravity_monitor.hpp for the equations).
#include "gravity_monitor.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace fusegraph::hybrid {

void GravityMonitor::reset() {
  out_ = GravityMonitorOutput{};
  g_hat_ = config_.gravity;
  p_g_ = config_.p0;
  out_.g_hat = g_hat_;
  run_ = 0.0;
  off_run_ = 0.0;
  since_accept_ = 0.0;
  reacquired_ = false;
  qri_prev_ = false;
  u_hat_ = Eigen::Vector3d::UnitZ();
  p_u_ = 1.0;
  u_seeded_ = false;
  lockout_count_ = 0;
  missing_ = 0;
  reacquisitions_ = 0;
  lockouts_ = 0;
  rest_ = RestDetector(config_.rest);
  rest_reseeds_ = 0;
  frozen_sensor_ = FrozenSensor(config_.stuck_s);
}

void GravityMonitor::set_rest_statistics(double gravity, double sigma_norm, double sigma_gyro) {
  if (std::isfinite(gravity) && gravity > 0.0) g_hat_ = gravity;
  if (std::isfinite(sigma_norm) && sigma_norm > 0.0) config_.sigma_norm = sigma_norm;
  if (std::isfinite(sigma_gyro) && sigma_gyro > 0.0) config_.sigma_gyro = sigma_gyro;
  out_.g_hat = g_hat_;
}

// Vector Mahalanobis test of §5.3 with F1's own gyro-propagated gravity direction û.
bool GravityMonitor::vector_test(const Eigen::Vector3d& a, const Eigen::Vector3d& gyro,
                                 double g_pred, double dt, double median_dt, bool needed) {
  // û ← exp(−[ω]× dt)·û (u = Rᵀe_z obeys u̇ = u × ω), Rodrigues' formula with k = −ω dt, a = |k|:
  //   û ← û cos a + (k × û) sin(a)/a + k (k·û) (1 − cos a)/a².
  // A sample turns by less than 0.1 rad but at extreme rates: there sin(a)/a and (1 − cos a)/a²
  // come from their series to a⁶ (next terms < 3e-14), without the cos/sin calls (35 → 12 ns).
  const Eigen::Vector3d k = -gyro * dt;
  const double a2 = k.squaredNorm();
  double sinc = 1.0, versinc = 0.5;  // sin(a)/a, (1 − cos a)/a²
  if (a2 < 0.01) {
    sinc = 1.0 - a2 / 6.0 * (1.0 - a2 / 20.0 * (1.0 - a2 / 42.0));
    versinc = 0.5 * (1.0 - a2 / 12.0 * (1.0 - a2 / 30.0 * (1.0 - a2 / 56.0)));
  } else {
    const double a = std::sqrt(a2);
    sinc = std::sin(a) / a;
    versinc = (1.0 - std::cos(a)) / a2;
  }
  u_hat_ = u_hat_ * (1.0 - a2 * versinc) + k.cross(u_hat_) * sinc + k * (k.dot(u_hat_) * versinc);
  // The rotation keeps |û| = 1 to rounding; one Newton step of 1/√(|û|²) holds it there without
  // a square root and a division on the hot path (|û|² − 1 = ε → ε²-accurate).
  u_hat_ *= 0.5 * (3.0 - u_hat_.squaredNorm());
  // p_u += σ_ω²·T̄·dt: σ_ω per sample as the density σ_ω²·T̄ ((σ_ω T)² on a regular log).
  p_u_ += config_.sigma_gyro * config_.sigma_gyro * median_dt * dt;
  if (!u_seeded_) return true;  // no reference direction yet: the norm test decides
  if (!needed) return false;    // another test rejected the sample: d² would not change that
  // "more than lockout_s without an accept" = more than lround(lockout_s / T̄) samples.
  if (since_accept_ > config_.lockout_s + 0.5 * median_dt && gyro.norm() < config_.lockout_omega) {
    // Lock-out guard: nothing accepted for long while the gyro says "still": norm test alone.
    if (lockout_count_ == 0) ++lockouts_;
    ++lockout_count_;
    u_seeded_ = false;
    return true;
  }
  const Eigen::Vector3d r = a - g_pred * u_hat_;
  const double s0 = config_.sigma_norm * config_.sigma_norm + config_.sigma_qs * config_.sigma_qs;
  const double r_par = r.dot(u_hat_);
  const double r_perp2 = std::max(0.0, r.squaredNorm() - r_par * r_par);
  const double d2 = r_par * r_par / s0 + r_perp2 / (g_pred * g_pred * p_u_ + s0);
  out_.mahalanobis = d2;
  return d2 <= config_.vector_threshold;
}

void GravityMonitor::track_direction(const Eigen::Vector3d& a) {
  const double norm = a.norm();
  if (!(norm > 0.0)) return;
  const Eigen::Vector3d measured = a / norm;
  const double s0 = config_.sigma_norm * config_.sigma_norm + config_.sigma_qs * config_.sigma_qs;
  const double r_u = s0 / (g_hat_ * g_hat_);
  if (!u_seeded_) {
    u_hat_ = measured;
    p_u_ = r_u;
    u_seeded_ = true;
    lockout_count_ = 0;
    return;
  }
  const double gain = p_u_ / (p_u_ + r_u);
  u_hat_ += gain * (measured - u_hat_);
  u_hat_.normalize();
  p_u_ *= 1.0 - gain;
}

const GravityMonitorOutput& GravityMonitor::step(const Eigen::Vector3d& accel,
                                                 const Eigen::Vector3d* gyro, double dt,
                                                 double median_dt, bool long_gap) {
  out_.gamma_f = true;
  out_.mahalanobis = 0.0;
  bool frozen = false;
  if (gyro != nullptr) {
    // A frozen sensor repeats every channel exactly (see the header; FrozenSensor, counted in
    // median sample periods); its end is a long gap.
    frozen = frozen_sensor_.update(*gyro, accel, median_dt > 0.0 ? median_dt : dt);
    if (frozen_sensor_.ended()) long_gap = true;
  }
  if (long_gap) {  // re-acquisition: QRI must be earned again, û re-seeded by the next accept
    run_ = 0.0;
    u_seeded_ = false;
    rest_.reset();  // the gap is no evidence of stillness
  }
  const double p_pred = p_g_ + config_.q_g * dt;  // ALGORITHM §5.3 predict
  const double r_g = config_.sigma_norm * config_.sigma_norm + config_.sigma_qs * config_.sigma_qs;
  const double s = p_pred + r_g;
  out_.s = s;
  bool raw = false;
  const bool gyro_ok = gyro != nullptr && gyro->allFinite();
  if (!accel.allFinite()) {
    ++missing_;
    out_.innovation = 0.0;
  } else if (frozen) {  // no evidence of anything: raw = 0, ĝ and û left alone
    out_.innovation = 0.0;
  } else {
    const double e = accel.norm() - g_hat_;
    out_.innovation = e;
    raw = e * e <= config_.kappa * config_.kappa * s;  // covariance test, §5.3
    // The gate needs a gyro: without one connected it is off (issue 13 item 6: QRI stayed 0 on
    // every sample); a connected gyro's missing sample fails it.
    if (config_.gyro_gate > 0.0 && gyro != nullptr)
      raw = raw && gyro_ok && gyro->squaredNorm() < config_.gyro_gate * config_.gyro_gate;
    if (config_.vector_test && gyro_ok) {
      const bool vector_ok = vector_test(accel, *gyro, g_hat_, long_gap ? 0.0 : dt, median_dt, raw);
      raw = raw && vector_ok;
    }
    // Rest (§13.6): quasi-static whatever the tests said; a rejecting norm test means ĝ is
    // stale, so re-seed it (and û) from the low-passed accelerometer.
    out_.rest = config_.rest_reseed && gyro_ok && rest_.update(*gyro, &accel, dt);
    if (out_.rest && !raw) {
      const double e_rest = rest_.accel_lowpass().norm() - g_hat_;
      if (e_rest * e_rest > config_.kappa * config_.kappa * s) {
        g_hat_ = rest_.accel_lowpass().norm();
        p_g_ = r_g;
        ++rest_reseeds_;
      } else {
        p_g_ = p_pred;
      }
      u_seeded_ = false;
      if (config_.vector_test) track_direction(rest_.accel_lowpass());
      raw = true;
    } else if (raw) {
      const double gain = p_pred / s;
      g_hat_ += gain * e;
      p_g_ = (1.0 - gain) * p_pred;
      if (config_.vector_test) track_direction(accel);
    }
  }
  if (!raw) p_g_ = p_pred;
  // Durations: each sample adds its dt (after a long gap: one median dt, the gap itself is no
  // evidence of anything); a threshold d is met at d − T̄/2 (see the header).
  const double span = long_gap ? median_dt : dt;
  const double half = 0.5 * median_dt;
  since_accept_ = raw ? 0.0 : since_accept_ + span;
  if (raw) reacquired_ = false;
  if (config_.reacquire_s > 0.0 && since_accept_ > config_.reacquire_s + half && !reacquired_) {
    p_g_ += config_.sigma_reacquire * config_.sigma_reacquire;  // re-acquisition, §5.3
    reacquired_ = true;
    ++reacquisitions_;
  }
  run_ = raw ? run_ + span : 0.0;
  const bool qri = raw && run_ >= config_.debounce_s - half;  // debounce, §5.3
  if (qri && !qri_prev_ && off_run_ >= config_.forget_min_off_s - half) {
    out_.gamma_f = false;  // §5.2
  }
  off_run_ = qri ? 0.0 : off_run_ + span;
  qri_prev_ = qri;
  out_.raw = raw;
  out_.qri = qri;
  out_.g_hat = g_hat_;
  return out_;
}

}  // namespace fusegraph::hybrid
