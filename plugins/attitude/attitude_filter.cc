// AttitudeFilter (see attitude_filter.hpp; equations (1)-(4) are in the header and README.md).
#include "attitude_filter.hpp"

#include <algorithm>
#include <cmath>

#include "fusegraph/math/fast_math.hpp"
#include "fusegraph/math/rotation.hpp"

namespace fusegraph::attitude {

namespace {

bool within(const Eigen::Vector3d& v, double bound) {
  return v.allFinite() && v.cwiseAbs().maxCoeff() <= bound;
}

}  // namespace

AttitudeFilter::AttitudeFilter(const AttitudeFilterParams& params)
    : params_(params),
      rest_(params.rest),
      frozen_sensor_(params.stuck_time),
      shock_(params.shock_accel, params.shock_width, params.quasi_static_min, params.gravity) {
  const double tau2 = params_.tau_acc * params_.tau_acc;
  // ω_n = √2/τ  ⇒  r_c = g² q_ε / ω_n⁴ = g² q_ε τ⁴ / 4   (eq. 3)
  r_c_ = params_.gravity * params_.gravity * params_.gyro_noise * params_.gyro_noise * tau2 * tau2 /
         4.0;
  q_tilt_ = params_.gyro_noise * params_.gyro_noise;
  tilt_cap_ = params_.tilt_sigma_max * params_.tilt_sigma_max;
  q_bias_ = params_.bias_random_walk * params_.bias_random_walk;
  bias_cap_ = params_.bias_sigma_init * params_.bias_sigma_init;
  reset();
}

void AttitudeFilter::reset() {
  clear_state();
  reacquisitions_ = recoveries_ = spikes_ = 0;
  shock_.reset();
  frozen_sensor_.reset();
}

void AttitudeFilter::clear_state() {
  rest_.reset();
  q_.setIdentity();
  bias_ = params_.initial_bias;
  velocity_.setZero();
  have_last_accel_ = false;
  transition_ = {};
  interval_time_ = 0.0;
  interval_has_accel_ = corrected_ = false;
  p_.set_zero();
  innovation_.setZero();
  s_.setZero();
  nis_ = 0.0;
  initialized_ = false;
  acquiring_ = acquired_once_ = false;
  acquisition_ = {};
  correction_.setIdentity();
  still_time_ = 0.0;
  spike_history_ = 0;
}

bool AttitudeFilter::quasi_static(const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel) const {
  return std::abs(accel.norm() - params_.gravity) < params_.quasi_static_accel &&
         (gyro - bias_).norm() < params_.quasi_static_gyro;
}

void AttitudeFilter::begin_acquisition(const Eigen::Vector3d& accel) {
  acquiring_ = true;
  acquisition_ = {};
  correction_.setIdentity();
  still_time_ = 0.0;
  initialized_ = true;
  ++reacquisitions_;
  accumulate(accel, 0.0, false);
}

void AttitudeFilter::accumulate(const Eigen::Vector3d& accel, double dt, bool still) {
  // The specific force in the gyro frame of the acquisition (q̂ without the tilt correction).
  const Eigen::Vector3d f = correction_.conjugate() * (q_ * accel);
  const double w = dt > 0.0 ? dt : 1e-9;  // the first sample counts until others arrive
  acquisition_.sum_all += w * f;
  acquisition_.time_all += dt;
  if (still) {
    acquisition_.sum_still += w * f;
    acquisition_.time_still += dt;
  }
  // The tilt of the mean (of the quasi-static samples when there are enough of them): the
  // smallest world-frame rotation that turns it onto +z (heading kept).
  const Eigen::Vector3d& mean = acquisition_.time_still >= params_.quasi_static_min
                                    ? acquisition_.sum_still
                                    : acquisition_.sum_all;
  const Eigen::Quaterniond frame = correction_.conjugate() * q_;
  correction_ = Eigen::Quaterniond::FromTwoVectors(mean, Eigen::Vector3d::UnitZ());
  q_ = (correction_ * frame).normalized();
}

void AttitudeFilter::end_acquisition(bool at_rest) {
  acquiring_ = false;
  velocity_.setZero();
  have_last_accel_ = false;
  transition_ = {};
  interval_time_ = 0.0;
  interval_has_accel_ = false;
  const Eigen::Matrix3d bias_block = p_.bb;
  const bool first = !acquired_once_;
  p_.set_zero();
  // Start at the loop's steady state, as the low-pass it is equivalent to: a larger tilt
  // variance would make the first seconds a high-bandwidth filter that lets the dynamic
  // accelerations through (the white-velocity model is optimistic about them). For the double
  // integrator δv̇ = g·ε, ε̇ = w (q_ε) measured with r_c: with r' = r_c/g²,
  //   P_εε = √2·q^¾·r'^¼,  P_vε = ±g·√(q·r'),  P_vv = √2·g²·q^¼·r'^¾.
  const double r1 = r_c_ / (params_.gravity * params_.gravity), q = q_tilt_;
  const double p_ee = std::sqrt(2.0) * std::pow(q, 0.75) * std::pow(r1, 0.25);
  const double p_ve = params_.gravity * std::sqrt(q * r1);
  const double p_vv =
      std::sqrt(2.0) * params_.gravity * params_.gravity * std::pow(q, 0.25) * std::pow(r1, 0.75);
  p_.ee.diagonal().setConstant(p_ee);
  p_.ve(0, 1) = p_ve;
  p_.ve(1, 0) = -p_ve;
  // The body may be moving when the acquisition ends, and v̂ starts at 0: δv is then the
  // body's velocity (a wrong "v = 0" would otherwise be explained by tilt and bias).
  const double sigma_v = at_rest ? 0.0 : params_.velocity_sigma_acquired;
  p_.vv.diagonal().setConstant(p_vv + sigma_v * sigma_v);
  if (!first) {
    p_.bb = bias_block;
  } else if (params_.estimate_bias) {
    p_.bb.diagonal().setConstant(params_.bias_sigma_init * params_.bias_sigma_init);
  }
  acquired_once_ = true;
}

// a was measured accel_delay before this sample: R(t − d)·a = R(t)·exp(−[ω]× d)·a, to first
// order in the few milliseconds of d (the acquisition and the loop see the same compensation).
Eigen::Vector3d AttitudeFilter::delay_compensated(const Eigen::Vector3d& accel,
                                                  const Eigen::Vector3d& gyro) const {
  return accel - ((gyro - bias_) * params_.accel_delay).cross(accel);
}

void AttitudeFilter::correct(bool rest) {
  const double t = interval_time_;
  p_.propagate(transition_);
  p_.add_process_noise(t, params_.gravity, q_tilt_, tilt_cap_,
                       params_.estimate_bias ? q_bias_ : 0.0, bias_cap_);
  if (interval_has_accel_) {
    correct_velocity((rest ? params_.rest_velocity_noise * params_.rest_velocity_noise : r_c_) / t);
    corrected_ = true;
  }
  if (rest && params_.estimate_bias) {
    correct_bias_at_rest(params_.rest_bias_noise * params_.rest_bias_noise / t);
  }
  transition_ = {};
  interval_time_ = 0.0;
  interval_has_accel_ = false;
}

void AttitudeFilter::correct_velocity(double noise) {
  // H = [I₂ 0 0]: S = P_vv + R, K = P_·v S⁻¹   (eq. 3)
  const ErrorCovariance::VelocityGain k = p_.condition_on_velocity(noise);
  innovation_ = velocity_;
  s_ = k.s;
  nis_ = innovation_.dot(k.s_inv * innovation_);
  apply_correction(k.v * innovation_, k.e * innovation_, k.b_t.transpose() * innovation_);
}

void AttitudeFilter::correct_bias_at_rest(double noise) {
  // z = ω_lp (the low-passed gyro at rest) = b + n, H = [0 0 −I₃]   (eq. 4)
  const Eigen::Matrix<double, 7, 3> k = p_.condition_on_bias(noise);
  const Eigen::Matrix<double, 7, 1> dx = k * (rest_.gyro_lowpass() - bias_);
  apply_correction(dx.head<2>(), dx.segment<2>(2), dx.tail<3>());
}

void AttitudeFilter::apply_correction(const Eigen::Vector2d& dv, const Eigen::Vector2d& tilt,
                                      const Eigen::Vector3d& db) {
  velocity_ -= dv;
  // q̂ ← exp(−ε̂) ⊗ q̂ with ε̂ = (ε_x, ε_y, 0): a horizontal world-frame rotation, written out.
  const double ex = -tilt.x(), ey = -tilt.y(), angle2 = ex * ex + ey * ey;
  double w, k;
  if (angle2 < 1e-6) {  // series of cos(φ/2) and sin(φ/2)/φ, exact to rounding here
    w = 1.0 - angle2 * (1.0 / 8.0 - angle2 / 384.0);
    k = 0.5 - angle2 * (1.0 / 48.0 - angle2 / 3840.0);
  } else {
    const double angle = std::sqrt(angle2);
    w = std::cos(0.5 * angle);
    k = std::sin(0.5 * angle) / angle;
  }
  const double x = k * ex, y = k * ey;
  const double qw = q_.w(), qx = q_.x(), qy = q_.y(), qz = q_.z();
  fast_math::store_renormalized(w * qw - x * qx - y * qy, w * qx + x * qw + y * qz,
                                w * qy - x * qz + y * qw, w * qz + x * qy - y * qx, &q_);
  if (params_.estimate_bias) {
    bias_ = (bias_ - db).cwiseMax(-params_.bias_max).cwiseMin(params_.bias_max);
  }
}

Eigen::Quaterniond AttitudeFilter::orientation_at_stamp() const {
  if (params_.gyro_latency == 0.0) return q_;
  // (5) the motion since the instant the last sample measured (a small angle: the libm-free
  // series of the strapdown step, as in integrate())
  return fast_math::propagate_attitude(q_, last_gyro_ - bias_, params_.gyro_latency);
}

int AttitudeFilter::missing_steps(double dt, double nominal_dt) {
  return nominal_dt > 0.0 && dt > 1.5 * nominal_dt
             ? static_cast<int>(std::min(32.0, std::round(dt / nominal_dt)))
             : 1;
}

void AttitudeFilter::integrate(const Eigen::Vector3d& gyro, double dt, int steps) {
  if (steps == 1) {
    fast_math::propagate_attitude_in_place(&q_, gyro - bias_, dt);
  } else {
    // Samples were dropped: the rate at the missing instants t_j, j = 1..n, is interpolated
    // linearly between the previous accepted sample (j = 0) and this one (j = n).
    const double h = dt / steps;
    for (int j = 1; j <= steps; ++j) {
      const double f = static_cast<double>(j) / steps;
      const Eigen::Vector3d w = last_gyro_ + f * (gyro - last_gyro_) - bias_;
      q_ = q_ * rotation::quaternion_exp<double>(w * h);
    }
    q_.normalize();
  }
  last_gyro_ = gyro;
}

void AttitudeFilter::replace_spike(const Eigen::Vector3d& gyro, double dt) {
  // q = q_{k−1} ⊗ exp(w_k dt_k) ⊗ exp(w dt) with the outlier w_k; the neighbours' mean w̄ for it:
  // q ← q ⊗ exp(w dt)⁻¹ ⊗ exp(w_k dt_k)⁻¹ ⊗ exp(w̄ dt_k) ⊗ exp(w dt)   (w = rates − b̂)
  if (params_.gyro_spike > 0.0 && spike_history_ >= 2) {
    const Eigen::Vector3d mean = 0.5 * (spike_prev_ + gyro);
    const double excursion = (spike_cur_ - mean).cwiseAbs().maxCoeff();
    const double disagreement = (gyro - spike_prev_).cwiseAbs().maxCoeff();
    if (excursion > params_.gyro_spike && disagreement <= 0.5 * params_.gyro_spike) {
      const Eigen::Quaterniond a = rotation::quaternion_exp<double>((gyro - bias_) * dt);
      const Eigen::Quaterniond outlier =
          rotation::quaternion_exp<double>((spike_cur_ - bias_) * spike_dt_);
      const Eigen::Quaterniond fixed = rotation::quaternion_exp<double>((mean - bias_) * spike_dt_);
      q_ = (q_ * a.conjugate() * outlier.conjugate() * fixed * a).normalized();
      spike_cur_ = mean;
      ++spikes_;
    }
  }
  spike_prev_ = spike_cur_;
  spike_cur_ = gyro;
  spike_dt_ = dt;
  spike_history_ = std::min(2, spike_history_ + 1);
}

SampleUse AttitudeFilter::update(const Eigen::Vector3d& gyro, const Eigen::Vector3d* accel_in,
                                 double dt, bool quasi_static_evidence, double nominal_dt) {
  corrected_ = false;  // true only on a sample whose correction used a velocity measurement
  const int spike_history = spike_history_;
  spike_history_ = 0;  // kept only by a sample integrated in the loop below
  if (!within(gyro, params_.gyro_max)) return SampleUse::kRejected;
  if (initialized_ && !(dt > 0.0 && std::isfinite(dt))) return SampleUse::kRejected;
  const Eigen::Vector3d* accel =
      accel_in != nullptr && within(*accel_in, params_.accel_max) ? accel_in : nullptr;
  // Frozen sensor (see stuck_time; FrozenSensor): every channel repeated for stuck_time, counted
  // in nominal sample periods (a rejected sample's dt is carried into the next one by the caller).
  if (accel != nullptr && frozen_sensor_.update(gyro, *accel, nominal_dt > 0.0 ? nominal_dt : dt)) {
    return SampleUse::kRejected;
  }
  if (!initialized_ || dt > params_.max_gap) {
    // Start, or a gap too long to bridge with the gyro: keep the heading, acquire the tilt anew.
    rest_.reset();
    rest_.update(gyro, accel, dt);
    last_gyro_ = gyro;
    if (accel == nullptr) {  // nothing to take the tilt from yet: wait for the next sample
      if (initialized_) acquiring_ = true, acquisition_ = {}, correction_.setIdentity();
      return SampleUse::kRejected;
    }
    begin_acquisition(*accel);
    return SampleUse::kReacquired;
  }
  const bool at_rest = rest_.update(gyro, accel, dt);
  const bool rest = at_rest && params_.rest_updates;
  const int steps = missing_steps(dt, nominal_dt);
  if (acquiring_) {
    // Acquisition (VQF's start of its low-pass): the tilt is that of the mean specific force in
    // the gyro frame, over acquire_s, or until rest; quasi-static samples (held for
    // quasi_static_min, from the qri input or the internal test) are preferred. Nothing is
    // corrected and no bias is learnt meanwhile: a start in fast motion is a transient.
    integrate(gyro, dt, steps);
    if (accel == nullptr) return SampleUse::kPropagated;
    const bool quasi_static_now = quasi_static_evidence || quasi_static(gyro, *accel);
    still_time_ = quasi_static_now ? still_time_ + dt : 0.0;
    accumulate(delay_compensated(*accel, gyro), dt, still_time_ >= params_.quasi_static_min);
    if (acquisition_.time_all >= params_.acquire || at_rest) end_acquisition(at_rest);
    return SampleUse::kUpdated;
  }
  // (1) strapdown integration of the bias-corrected rate over this sample's dt
  integrate(gyro, dt, steps);
  spike_history_ = spike_history;
  if (steps == 1) {
    replace_spike(gyro, dt);
  } else {  // a drop-out: the previous samples are no neighbours of this one
    spike_history_ = 0;
  }
  // The first two rows of R(q̂): all that (1) and (2) need.
  const double qw = q_.w(), qx = q_.x(), qy = q_.y(), qz = q_.z();
  ErrorCovariance::Matrix23 r_xy;
  r_xy << 1.0 - 2.0 * (qy * qy + qz * qz), 2.0 * (qx * qy - qw * qz), 2.0 * (qx * qz + qw * qy),
      2.0 * (qx * qy + qw * qz), 1.0 - 2.0 * (qx * qx + qz * qz), 2.0 * (qy * qz - qw * qx);
  transition_.append(dt, params_.gravity, r_xy);
  interval_time_ += dt;
  SampleUse use = SampleUse::kPropagated;
  if (accel != nullptr) {
    const Eigen::Vector2d accel_world = r_xy * delay_compensated(*accel, gyro);
    if (steps == 1 || !have_last_accel_) {
      velocity_ += accel_world * dt;
    } else {  // ∫ a dt over the drop-out with a linearly interpolated a (as for the rate)
      const double w_last = 0.5 * (steps - 1) / steps;
      velocity_ += (w_last * last_accel_world_ + (1.0 - w_last) * accel_world) * dt;
    }
    last_accel_world_ = accel_world;
    have_last_accel_ = true;
    // A shock (shock_accel, shock_width): once quasi-static evidence has held quasi_static_min
    // after it, θ² on the tilt variances and the velocity bound² on the velocity variances
    // (ALGORITHM §13.5: a bounded inflation on a debounced return to quasi-static).
    if (shock_.update(*accel, gyro - bias_, dt, accel_world,
                      quasi_static_evidence || quasi_static(gyro, *accel))) {
      const double grow = shock_.rotation() * shock_.rotation();
      const double dv2 = shock_.velocity() * shock_.velocity();
      for (int i = 0; i < 2; ++i) {
        p_.ee(i, i) = std::min(p_.ee(i, i) + grow, tilt_cap_);
        p_.vv(i, i) += dv2;
      }
    }
    interval_has_accel_ = true;
    use = SampleUse::kUpdated;
  }
  if (interval_time_ >= params_.correction_interval) correct(rest);
  // A NaN anywhere reaches these within a correction (cheaper than testing every entry).
  if (!std::isfinite(q_.w() + q_.x() + q_.y() + q_.z() + bias_.sum() + velocity_.sum() +
                     p_.vv.trace() + p_.ee.trace() + p_.bb.trace())) {
    // Recovery: forget the state (not the configuration) and re-acquire from the next sample.
    clear_state();
    ++recoveries_;
    return SampleUse::kRejected;
  }
  return use;
}

}  // namespace fusegraph::attitude
