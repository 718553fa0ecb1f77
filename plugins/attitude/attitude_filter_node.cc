// Node `attitude_filter` (see attitude_filter_node.hpp).
#include "attitude_filter_node.hpp"

#include <algorithm>

#include "attitude_params.hpp"
#include "fusegraph/math/rotation.hpp"
#include "fusegraph/plugin.hpp"

namespace fusegraph::attitude {

void AttitudeFilterNode::configure(const Params& p, Ports& ports) {
  params_ = read_attitude_params(p);
  ports_.declare(ports);
  ports.output("gyro_bias", types::kVector3, bias_out_, "estimated gyro bias, rad/s");
  ports.output("tilt_covariance", types::covariance(2), tilt_cov_out_,
               "covariance of the world-frame tilt error, rad²");
  ports.output("rest", types::kFlag, rest_out_, "rest detected (ZUPT and bias updates)");
  innovation_.declare(ports, 2,
                      {.innovation = "pseudo-velocity v̂, m/s",
                       .covariance = "innovation covariance, (m/s)²",
                       .nis = "normalised innovation squared v̂ᵀS⁻¹v̂"});
}

void AttitudeFilterNode::reset() {
  filter_ = AttitudeFilter(params_);
  clock_.configure(params_.max_gap);
  pending_dt_ = 0.0;
  skipped_run_ = 0;
  samples_ = updated_ = propagated_ = rejected_ = missing_gyro_ = missing_accel_ = 0;
  rest_samples_ = 0;
}

void AttitudeFilterNode::step(const Tick& tick) {
  ++samples_;
  // Rows the clock source dropped (a clock set back, say) took their time and rotation with
  // them, though the next stamp follows regularly: counted as skipped here, as this node's own.
  skipped_run_ += tick.dropped;
  const double t = ports_.gyro.valid() ? ports_.gyro.stamp() : tick.time;
  const Eigen::Vector3d gyro = ports_.gyro.value();
  if (!ports_.gyro.valid() || !gyro.allFinite()) {
    ++missing_gyro_;
    publish(t, false);
    return;
  }
  if (!SampleClock::accepted(clock_.tick(t))) {
    ++skipped_run_;
    publish(t, false);
    return;
  }
  Eigen::Vector3d accel;
  const Eigen::Vector3d* accel_ptr = nullptr;
  if (ports_.accel.valid() && ports_.accel.value().allFinite()) {
    accel = ports_.accel.value();
    accel_ptr = &accel;
  } else {
    ++missing_accel_;
  }
  double dt = clock_.dt() + pending_dt_;
  // Rows skipped for their stamps (a clock set back) still took time: their rotation is lost,
  // so a run of them longer than max_gap_s counts as a long gap (re-acquire), not as regular.
  if (static_cast<double>(skipped_run_) * clock_.median_dt() > params_.max_gap) {
    dt = std::max(dt, 2.0 * params_.max_gap);
  }
  skipped_run_ = 0;
  const SampleUse use = filter_.update(gyro, accel_ptr, dt, ports_.qri.on(), clock_.median_dt());
  pending_dt_ = use == SampleUse::kRejected && filter_.initialized() ? dt : 0.0;
  switch (use) {
    case SampleUse::kUpdated:
      ++updated_;
      break;
    case SampleUse::kPropagated:
      ++propagated_;
      break;
    case SampleUse::kRejected:
      ++rejected_;
      break;
    case SampleUse::kReacquired:
      break;
  }
  rest_samples_ += filter_.at_rest() ? 1 : 0;
  publish(t, filter_.corrected());  // innovation, S, NIS exist on a correction only
}

void AttitudeFilterNode::publish(double t, bool updated) {
  if (!filter_.initialized()) {
    for (OutputPortBase* o :
         {static_cast<OutputPortBase*>(&ports_.quaternion),
          static_cast<OutputPortBase*>(&ports_.euler), static_cast<OutputPortBase*>(&bias_out_),
          static_cast<OutputPortBase*>(&tilt_cov_out_), static_cast<OutputPortBase*>(&rest_out_)}) {
      o->invalidate(t);
    }
    innovation_.invalidate(t);
    return;
  }
  const Eigen::Quaterniond q = filter_.orientation_at_stamp();
  if (ports_.quaternion.connected()) ports_.quaternion.set(rotation::to_wxyz(q), t);
  if (ports_.euler.connected()) ports_.euler.set(rotation::quaternion_to_euler(q), t);
  if (bias_out_.connected()) bias_out_.set(filter_.gyro_bias(), t);
  if (tilt_cov_out_.connected()) {
    // Invalid until the first acquisition ends: P is zero then, which is no certainty (the
    // tilt is the mean specific force's, not yet a filter estimate). The simulator's fault
    // tests (tests/simulate/fault_recovery_test.cc) found the zero matrix written as valid.
    if (filter_.acquired()) {
      const Eigen::Matrix2d c = filter_.tilt_covariance();
      tilt_cov_out_.set(Eigen::Vector4d(c(0, 0), c(0, 1), c(1, 0), c(1, 1)), t);
    } else {
      tilt_cov_out_.invalidate(t);
    }
  }
  if (rest_out_.connected()) rest_out_.set(filter_.at_rest() ? 1.0 : 0.0, t);
  innovation_.write(t, updated, filter_.innovation(), filter_.innovation_covariance(),
                    filter_.nis());
}

void AttitudeFilterNode::report(Report& r) const {
  r.count("samples", samples_);
  r.count("corrected", updated_);
  if (propagated_ > 0)
    r.count("propagated only", propagated_, "accelerometer missing or beyond accel_max");
  if (rejected_ > 0) r.count("rejected", rejected_, "gyro beyond gyro_max, or no tilt yet");
  if (missing_gyro_ > 0) r.count("gyro missing or non-finite", missing_gyro_, "skipped");
  if (missing_accel_ > 0) r.count("accel missing or non-finite", missing_accel_);
  if (filter_.frozen() > 0) {
    r.count("frozen sensor", filter_.frozen(), "readings repeated for stuck_s: rejected");
  }
  if (filter_.shocks() > 0) {
    r.count("shocks", filter_.shocks(), "beyond shock_accel, narrow: tilt variance grown");
  }
  if (filter_.spikes() > 0) {
    r.count("gyro outliers replaced", filter_.spikes(), "one sample beyond gyro_spike");
  }
  r.count("at rest", rest_samples_);
  r.count("tilt (re-)acquisitions", filter_.reacquisitions());
  if (filter_.recoveries() > 0) {
    r.count("state recoveries", filter_.recoveries(), "non-finite state re-initialised");
  }
  clock_.report(r);
}

}  // namespace fusegraph::attitude

FUSEGRAPH_REGISTER_NODE(fusegraph::attitude::AttitudeFilterNode, "attitude_filter",
                        "6D attitude: velocity-aided error-state KF with gyro bias and rest "
                        "detection (online)");
