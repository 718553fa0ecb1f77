// AttitudeSmoother (see attitude_smoother.hpp; equations (S1)-(S4)).
#include "attitude_smoother.hpp"

#include <algorithm>
#include <cmath>

#include "fusegraph/math/rotation.hpp"
#include "lowpass.hpp"

namespace fusegraph::attitude {

namespace {

/// Rate samples the interval [t_{k-1}, t_k] spans when samples were dropped (1 when regular).
int interval_steps(double dt, double nominal_dt) {
  return nominal_dt > 0.0 && dt > 1.5 * nominal_dt
             ? static_cast<int>(std::min(32.0, std::round(dt / nominal_dt)))
             : 1;
}

}  // namespace

AttitudeSmoother::AttitudeSmoother(const AttitudeFilterParams& params) : params_(params) {
  // The online filter's frozen-sensor and gyro-outlier tests reject or rewrite samples; the
  // passes here do not carry a rejected sample's time into the next one (the online node does),
  // so they are off in both passes (README "Parameters").
  params_.stuck_time = 0.0;
  params_.gyro_spike = 0.0;
}

void AttitudeSmoother::clear() {
  samples_.clear();
  estimates_.clear();
  median_dt_ = 0.0;
}

void AttitudeSmoother::compute_median_dt() {
  std::vector<double> dts;
  dts.reserve(samples_.size());
  for (std::size_t k = 1; k < samples_.size(); ++k) {
    dts.push_back(samples_[k].t - samples_[k - 1].t);
  }
  if (dts.empty()) {
    median_dt_ = 0.0;
    return;
  }
  const auto mid = dts.begin() + static_cast<std::ptrdiff_t>(dts.size() / 2);
  std::nth_element(dts.begin(), mid, dts.end());
  median_dt_ = *mid;
}

double AttitudeSmoother::long_gap_aware_dt(std::size_t k) const {
  const double dt = samples_[k].t - samples_[k - 1].t;
  return samples_[k].gap_before ? std::max(dt, 2.0 * params_.max_gap) : dt;
}

void AttitudeSmoother::smooth_bias() {
  const std::size_t n = samples_.size();
  if (!params_.estimate_bias) {
    for (Estimate& e : estimates_) e.gyro_bias = params_.initial_bias;
    return;
  }
  // A filter before the end of its first acquisition has learnt nothing: its bias covariance is
  // zero then, which (S1) would read as certainty, so it is not fused.
  std::vector<Eigen::Matrix3d> bias_cov(n);
  std::vector<char> forward_started(n);
  AttitudeFilter forward(params_);
  for (std::size_t k = 0; k < n; ++k) {
    const Sample& s = samples_[k];
    const double dt = k == 0 ? 0.0 : long_gap_aware_dt(k);
    forward.update(s.gyro, s.has_accel ? &s.accel : nullptr, dt, s.quasi_static, median_dt_);
    estimates_[k].gyro_bias = forward.gyro_bias();
    bias_cov[k] = forward.bias_covariance();
    forward_started[k] = forward.acquired();
  }
  // Backwards in time the rates change sign, and so does the bias the filter estimates.
  AttitudeFilterParams reversed = params_;
  reversed.initial_bias = -params_.initial_bias;
  AttitudeFilter backward(reversed);
  for (std::size_t k = n; k-- > 0;) {
    const Sample& s = samples_[k];
    const Eigen::Vector3d* accel = s.has_accel ? &s.accel : nullptr;
    if (k + 1 == n) {
      backward.update(-s.gyro, accel, 0.0, s.quasi_static);
    } else {
      // [t_k, t_k+1] carries the rate of sample k+1; a drop-out is bridged with the rates at the
      // missing instants t_k + j·h interpolated between samples k and k+1 (j = n .. 1).
      const Sample& next = samples_[k + 1];
      const double dt = long_gap_aware_dt(k + 1);
      const int steps = dt <= params_.max_gap ? interval_steps(dt, median_dt_) : 1;
      const double h = dt / steps;
      for (int j = steps; j >= 1; --j) {
        const Eigen::Vector3d w = s.gyro + (static_cast<double>(j) / steps) * (next.gyro - s.gyro);
        backward.update(-w, j == 1 ? accel : nullptr, h, j == 1 && s.quasi_static);
      }
    }
    if (!backward.acquired()) continue;
    if (!forward_started[k]) {
      estimates_[k].gyro_bias = -backward.gyro_bias();
      continue;
    }
    const Eigen::Matrix3d sum = bias_cov[k] + backward.bias_covariance();
    if (sum.determinant() > 0.0) {  // (S1)
      estimates_[k].gyro_bias +=
          bias_cov[k] * sum.inverse() * (-backward.gyro_bias() - estimates_[k].gyro_bias);
    }
  }
}

void AttitudeSmoother::smooth_segment(std::size_t begin, std::size_t end) {
  // (S2) the gyro frame, integrated with the smoothed bias
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (std::size_t k = begin; k < end; ++k) {
    if (k > begin) {
      const double dt = samples_[k].t - samples_[k - 1].t;
      const int steps = interval_steps(dt, median_dt_);
      const Eigen::Vector3d w0 = samples_[k - 1].gyro - estimates_[k - 1].gyro_bias;
      const Eigen::Vector3d w1 = samples_[k].gyro - estimates_[k].gyro_bias;
      const double h = dt / steps;
      for (int j = 1; j <= steps; ++j) {
        const Eigen::Vector3d w = w0 + (static_cast<double>(j) / steps) * (w1 - w0);
        q = q * rotation::quaternion_exp<double>(Eigen::Vector3d(w * h));
      }
      q.normalize();
    }
    estimates_[k].orientation = q;
  }
  // (S3) zero-phase low-pass of the specific force in that frame. A missing accelerometer
  // sample holds the previous one.
  ButterworthLowpass lowpass(params_.tau_acc);
  Eigen::Vector3d held = Eigen::Vector3d::Zero();
  bool any = false;
  for (std::size_t k = begin; k < end; ++k) {
    if (samples_[k].has_accel) {
      // The accelerometer lags the gyro by accel_delay: rotate it back by ω·d first.
      const Eigen::Vector3d& a = samples_[k].accel;
      const Eigen::Vector3d w = samples_[k].gyro - estimates_[k].gyro_bias;
      held = estimates_[k].orientation * (a - (w * params_.accel_delay).cross(a));
      any = true;
    }
    estimates_[k].lowpassed = held;
  }
  if (!any) return;  // no accelerometer sample at all: no inclination, estimates stay invalid
  std::size_t first = begin;
  while (!samples_[first].has_accel) ++first;
  for (std::size_t k = begin; k < first; ++k) estimates_[k].lowpassed = estimates_[first].lowpassed;
  // Start at the mean over the first τ seconds, so one sample does not set the start.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  std::size_t count = 0;
  for (std::size_t k = begin; k < end && samples_[k].t - samples_[begin].t <= params_.tau_acc;
       ++k, ++count) {
    mean += estimates_[k].lowpassed;
  }
  lowpass.start(mean / static_cast<double>(count));
  for (std::size_t k = begin; k < end; ++k) {
    const Eigen::Vector3d input = estimates_[k].lowpassed;
    if (k > begin) lowpass.step(samples_[k].t - samples_[k - 1].t);
    estimates_[k].lowpassed = lowpass.output();
    lowpass.hold(input);
  }
  lowpass.start(estimates_[end - 1].lowpassed);
  for (std::size_t k = end; k-- > begin;) {
    const Eigen::Vector3d input = estimates_[k].lowpassed;
    if (k + 1 < end) lowpass.step(samples_[k + 1].t - samples_[k].t);
    estimates_[k].lowpassed = lowpass.output();
    lowpass.hold(input);
  }
  // (S4) the inclination of the smoothed gravity direction
  for (std::size_t k = begin; k < end; ++k) {
    Estimate& e = estimates_[k];
    const Eigen::Vector3d up = e.lowpassed.normalized();
    if (!up.allFinite()) continue;
    e.orientation =
        (Eigen::Quaterniond::FromTwoVectors(up, Eigen::Vector3d::UnitZ()) * e.orientation)
            .normalized();
    if (params_.gyro_latency != 0.0) {  // (S5) the orientation at the stamp
      const Eigen::Vector3d w = samples_[k].gyro - e.gyro_bias;
      e.orientation = (e.orientation *
                       rotation::quaternion_exp<double>(Eigen::Vector3d(w * params_.gyro_latency)))
                          .normalized();
    }
    e.valid = e.orientation.coeffs().allFinite();
  }
}

void AttitudeSmoother::smooth() {
  const std::size_t n = samples_.size();
  estimates_.assign(n, Estimate{});
  if (n == 0) return;
  compute_median_dt();
  smooth_bias();
  std::size_t begin = 0;
  for (std::size_t k = 1; k <= n; ++k) {
    if (k == n || long_gap_aware_dt(k) > params_.max_gap) {
      smooth_segment(begin, k);
      begin = k;
    }
  }
}

}  // namespace fusegraph::attitude
