// AttitudeFilter (see attitude_filter.hpp; equations (1)-(4) are in the header and README.md).
#include "attitude_filter.hpp"

#include <algorithm>
#include <cmath>

#include "fusegraph/rotation.hpp"

namespace fusegraph::attitude {

namespace {

using Vector7d = Eigen::Matrix<double, 7, 1>;
constexpr int kV = 0, kE = 2, kB = 4;  // offsets of δv, ε, δb in the error state

bool within(const Eigen::Vector3d& v, double bound) {
  return v.allFinite() && v.cwiseAbs().maxCoeff() <= bound;
}

}  // namespace

AttitudeFilter::AttitudeFilter(const AttitudeFilterParams& params)
    : params_(params), rest_(params.rest) {
  const double tau2 = params_.tau_acc * params_.tau_acc;
  // ω_n = √2/τ  ⇒  r_c = g² q_ε / ω_n⁴ = g² q_ε τ⁴ / 4   (eq. 3)
  r_c_ = params_.gravity * params_.gravity * params_.gyro_noise * params_.gyro_noise * tau2 * tau2 /
         4.0;
  reset();
}

void AttitudeFilter::reset() {
  clear_state();
  reacquisitions_ = recoveries_ = 0;
}

void AttitudeFilter::clear_state() {
  rest_.reset();
  q_.setIdentity();
  bias_ = params_.initial_bias;
  velocity_.setZero();
  have_last_accel_ = false;
  p_.setZero();
  innovation_.setZero();
  s_.setZero();
  nis_ = 0.0;
  initialized_ = false;
  acquiring_ = false;
}

bool AttitudeFilter::quasi_static(const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel) const {
  return std::abs(accel.norm() - params_.gravity) < params_.quasi_static_accel &&
         (gyro - bias_).norm() < params_.quasi_static_gyro;
}

void AttitudeFilter::acquire(const Eigen::Vector3d& accel, double tilt_sigma) {
  // The world-frame rotation about a horizontal axis that brings R̂a onto +z: tilt from the
  // accelerometer, heading kept.
  const Eigen::Vector3d up = (q_ * accel).normalized();
  q_ = (Eigen::Quaterniond::FromTwoVectors(up, Eigen::Vector3d::UnitZ()) * q_).normalized();
  velocity_.setZero();
  const Eigen::Matrix3d bias_block = p_.block<3, 3>(kB, kB);
  p_.setZero();
  const double var = tilt_sigma * tilt_sigma;
  p_(kE, kE) = p_(kE + 1, kE + 1) = var;
  // δv starts at the size of its own measurement noise at a nominal 100 Hz.
  p_(kV, kV) = p_(kV + 1, kV + 1) = r_c_ * 100.0;
  if (initialized_) {
    p_.block<3, 3>(kB, kB) = bias_block;
  } else if (params_.estimate_bias) {
    p_.block<3, 3>(kB, kB).diagonal().setConstant(params_.bias_sigma_init *
                                                  params_.bias_sigma_init);
  }
  initialized_ = true;
  ++reacquisitions_;
}

void AttitudeFilter::propagate_covariance(const Eigen::Matrix3d& r, double dt) {
  // F = I + A dt + A² dt²/2 (A³ = 0): F_ve = G dt, F_eb = −R_xy dt, F_vb = F_ve F_eb / 2 (eq. 2)
  const double g = params_.gravity;
  Eigen::Matrix2d f_ve;
  f_ve << 0.0, g * dt, -g * dt, 0.0;
  const Eigen::Matrix<double, 2, 3> f_eb = -dt * r.topRows<2>();
  const Eigen::Matrix<double, 2, 3> f_vb = 0.5 * f_ve * f_eb;
  // X = F P, then P = X Fᵀ, block by block.
  ErrorCovariance x = p_;
  if (params_.estimate_bias) {
    x.middleRows<2>(kV) += f_ve * p_.middleRows<2>(kE) + f_vb * p_.middleRows<3>(kB);
    x.middleRows<2>(kE) += f_eb * p_.middleRows<3>(kB);
  } else {
    x.middleRows<2>(kV) += f_ve * p_.middleRows<2>(kE);
  }
  p_ = x;
  if (params_.estimate_bias) {
    p_.middleCols<2>(kV) +=
        x.middleCols<2>(kE) * f_ve.transpose() + x.middleCols<3>(kB) * f_vb.transpose();
    p_.middleCols<2>(kE) += x.middleCols<3>(kB) * f_eb.transpose();
  } else {
    p_.middleCols<2>(kV) += x.middleCols<2>(kE) * f_ve.transpose();
  }
  // Process noise; the tilt and bias variances stop growing at their initial σ (nothing is
  // learnt in an unobservable direction, and linearisation holds there).
  const double q_tilt = params_.gyro_noise * params_.gyro_noise * dt;
  const double tilt_cap = params_.tilt_sigma_moving * params_.tilt_sigma_moving;
  for (int i = kE; i < kE + 2; ++i) {
    if (p_(i, i) < tilt_cap) p_(i, i) += q_tilt;
  }
  if (params_.estimate_bias) {
    const double q_bias = params_.bias_random_walk * params_.bias_random_walk * dt;
    const double bias_cap = params_.bias_sigma_init * params_.bias_sigma_init;
    for (int i = kB; i < kB + 3; ++i) {
      if (p_(i, i) < bias_cap) p_(i, i) += q_bias;
    }
  }
}

void AttitudeFilter::correct_velocity(double noise) {
  // H = [I₂ 0 0]: S = P_vv + R, K = P_·v S⁻¹, P ← P − K S Kᵀ   (eq. 3)
  const Eigen::Matrix<double, 7, 2> pv = p_.middleCols<2>(kV);
  s_ = pv.middleRows<2>(kV);
  s_.diagonal().array() += noise;
  const Eigen::Matrix2d s_inv = s_.inverse();
  const Eigen::Matrix<double, 7, 2> k = pv * s_inv;
  innovation_ = velocity_;
  nis_ = innovation_.dot(s_inv * innovation_);
  p_.noalias() -= k * pv.transpose();
  apply_correction(k * innovation_);
}

void AttitudeFilter::correct_bias_at_rest(double noise) {
  // z = ω_lp (the low-passed gyro at rest) = b + n, H = [0 0 −I₃]   (eq. 4)
  const Eigen::Matrix<double, 7, 3> pb = p_.middleCols<3>(kB);
  Eigen::Matrix3d s = pb.middleRows<3>(kB);
  s.diagonal().array() += noise;
  const Eigen::Matrix<double, 7, 3> k = -pb * s.inverse();
  const Eigen::Vector3d y = rest_.gyro_lowpass() - bias_;
  p_.noalias() -= k * (-pb.transpose());
  apply_correction(k * y);
}

void AttitudeFilter::apply_correction(const Vector7d& dx) {
  velocity_ -= dx.segment<2>(kV);
  const Eigen::Vector3d tilt(dx(kE), dx(kE + 1), 0.0);
  q_ = (rotation::quaternion_exp<double>(-tilt) * q_).normalized();
  if (params_.estimate_bias) {
    bias_ = (bias_ - dx.segment<3>(kB)).cwiseMax(-params_.bias_max).cwiseMin(params_.bias_max);
  }
  p_ = 0.5 * (p_ + p_.transpose()).eval();
}

int AttitudeFilter::missing_steps(double dt, double nominal_dt) {
  return nominal_dt > 0.0 && dt > 1.5 * nominal_dt
             ? static_cast<int>(std::min(32.0, std::round(dt / nominal_dt)))
             : 1;
}

void AttitudeFilter::integrate(const Eigen::Vector3d& gyro, double dt, int steps) {
  if (steps == 1) {
    q_ = (q_ * rotation::quaternion_exp<double>((gyro - bias_) * dt)).normalized();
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

SampleUse AttitudeFilter::update(const Eigen::Vector3d& gyro, const Eigen::Vector3d* accel_in,
                                 double dt, bool quasi_static_evidence, double nominal_dt) {
  if (!within(gyro, params_.gyro_max)) return SampleUse::kRejected;
  if (initialized_ && !(dt > 0.0 && std::isfinite(dt))) return SampleUse::kRejected;
  const Eigen::Vector3d* accel =
      accel_in != nullptr && within(*accel_in, params_.accel_max) ? accel_in : nullptr;
  if (!initialized_ || dt > params_.max_gap) {
    // Start, or a gap too long to bridge with the gyro: keep the heading, take the tilt from
    // the accelerometer, and retake it at the first quasi-static sample.
    rest_.reset();
    rest_.update(gyro, accel, dt);
    if (accel == nullptr) {  // nothing to take the tilt from yet: wait for the next sample
      if (initialized_) {
        p_.block<2, 2>(kE, kE).diagonal().setConstant(params_.tilt_sigma_moving *
                                                      params_.tilt_sigma_moving);
        acquiring_ = true;
      }
      return SampleUse::kRejected;
    }
    const bool still = quasi_static_evidence || quasi_static(gyro, *accel);
    acquire(*accel, still ? params_.tilt_sigma_still : params_.tilt_sigma_moving);
    acquiring_ = !still;
    last_gyro_ = gyro;
    return SampleUse::kReacquired;
  }
  if (acquiring_ && accel != nullptr && (quasi_static_evidence || quasi_static(gyro, *accel))) {
    acquire(*accel, params_.tilt_sigma_still);
    acquiring_ = false;
    rest_.update(gyro, accel, dt);
    last_gyro_ = gyro;
    return SampleUse::kReacquired;
  }

  const bool rest = rest_.update(gyro, accel, dt) && params_.rest_updates;
  // (1) strapdown integration of the bias-corrected rate over this sample's dt
  const int steps = missing_steps(dt, nominal_dt);
  integrate(gyro, dt, steps);
  const Eigen::Matrix3d r = q_.toRotationMatrix();
  propagate_covariance(r, dt);
  SampleUse use = SampleUse::kPropagated;
  if (accel != nullptr) {
    const Eigen::Vector2d accel_world = r.topRows<2>() * *accel;
    if (steps == 1 || !have_last_accel_) {
      velocity_ += accel_world * dt;
    } else {  // ∫ a dt over the drop-out with a linearly interpolated a (as for the rate)
      const double w_last = 0.5 * (steps - 1) / steps;
      velocity_ += (w_last * last_accel_world_ + (1.0 - w_last) * accel_world) * dt;
    }
    last_accel_world_ = accel_world;
    have_last_accel_ = true;
    const double noise =
        rest ? params_.rest_velocity_noise * params_.rest_velocity_noise / dt : r_c_ / dt;
    correct_velocity(noise);
    use = SampleUse::kUpdated;
  }
  if (rest && params_.estimate_bias) {
    correct_bias_at_rest(params_.rest_bias_noise * params_.rest_bias_noise / dt);
  }
  if (!q_.coeffs().allFinite() || !p_.allFinite() || !bias_.allFinite() || !velocity_.allFinite()) {
    // Recovery: forget the state (not the configuration) and re-acquire from the next sample.
    clear_state();
    ++recoveries_;
    return SampleUse::kRejected;
  }
  return use;
}

}  // namespace fusegraph::attitude
