// Node `attitude_smoother` (see attitude_smoother_node.hpp).
#include "attitude_smoother_node.hpp"

#include <stdexcept>

#include "attitude_params.hpp"
#include "fusegraph/math/rotation.hpp"
#include "fusegraph/plugin.hpp"

namespace fusegraph::attitude {

void AttitudeSmootherNode::configure(const Params& p, Ports& ports) {
  params_ = read_attitude_params(p);
  ports_.declare(ports);
  ports.output("gyro_bias", types::kVector3, bias_out_, "smoothed gyro bias, rad/s");
  ports.output("gravity", types::kVector3, gravity_out_,
               "zero-phase low-passed specific force in the gyro frame, m/s²");
}

void AttitudeSmootherNode::reset() {
  smoother_ = AttitudeSmoother(params_);
  clock_.configure(params_.max_gap);
  row_sample_.clear();
  lost_run_ = 0;
  pass_ = 0;
  missing_gyro_ = missing_accel_ = rejected_ = 0;
}

void AttitudeSmootherNode::begin_pass(int pass) {
  pass_ = pass;
  if (pass == 1) smoother_.smooth();
}

void AttitudeSmootherNode::step(const Tick& tick) {
  if (pass_ == 0) {
    buffer(tick);
  } else {
    emit(tick);
  }
}

void AttitudeSmootherNode::buffer(const Tick& tick) {
  // No output in the buffering pass (nothing downstream steps in it).
  const Eigen::Vector3d gyro = ports_.gyro.value();
  std::int32_t index = -1;
  lost_run_ += tick.dropped;  // rows the clock source dropped took their time with them
  if (!ports_.gyro.valid() || !gyro.allFinite()) {
    ++missing_gyro_;
  } else if ((gyro.cwiseAbs().array() > params_.gyro_max).any()) {
    ++rejected_;
  } else if (SampleClock::accepted(clock_.tick(ports_.gyro.stamp()))) {
    AttitudeSmoother::Sample s;
    s.t = ports_.gyro.stamp();
    s.gyro = gyro;
    s.has_accel = ports_.accel.valid() && ports_.accel.value().allFinite();
    if (s.has_accel) {
      s.accel = ports_.accel.value();
    } else {
      ++missing_accel_;
    }
    s.quasi_static = ports_.qri.on();
    // A run of lost rows longer than max_gap_s is a long gap, as for attitude_filter.
    s.gap_before = static_cast<double>(lost_run_) * clock_.median_dt() > params_.max_gap;
    lost_run_ = 0;
    index = static_cast<std::int32_t>(smoother_.size());
    smoother_.add(s);
  } else {
    ++lost_run_;  // its stamp repeated or went back: its time is not in the stamps
  }
  row_sample_.push_back(index);
}

void AttitudeSmootherNode::emit(const Tick& tick) {
  const double t = ports_.gyro.valid() ? ports_.gyro.stamp() : tick.time;
  if (tick.index >= static_cast<std::int64_t>(row_sample_.size())) {
    throw std::runtime_error(name() + ": the second pass delivered more samples than the first");
  }
  // A skipped row holds the estimate of the last buffered sample before it.
  std::int32_t k = row_sample_[static_cast<std::size_t>(tick.index)];
  if (k >= 0 && smoother_.sample(static_cast<std::size_t>(k)).t != ports_.gyro.stamp()) {
    throw std::runtime_error(name() + ": the input changed between the two passes (stamp " +
                             std::to_string(ports_.gyro.stamp()) + ")");
  }
  if (k < 0) {
    for (std::int64_t i = tick.index; i >= 0 && k < 0; --i) {
      k = row_sample_[static_cast<std::size_t>(i)];
    }
  }
  if (k < 0 || !smoother_.estimate(static_cast<std::size_t>(k)).valid) {
    ports_.quaternion.invalidate(t);
    ports_.euler.invalidate(t);
    bias_out_.invalidate(t);
    gravity_out_.invalidate(t);
    return;
  }
  const AttitudeSmoother::Estimate& e = smoother_.estimate(static_cast<std::size_t>(k));
  if (ports_.quaternion.connected()) ports_.quaternion.set(rotation::to_wxyz(e.orientation), t);
  if (ports_.euler.connected()) ports_.euler.set(rotation::quaternion_to_euler(e.orientation), t);
  if (bias_out_.connected()) bias_out_.set(e.gyro_bias, t);
  if (gravity_out_.connected()) gravity_out_.set(e.lowpassed, t);
}

void AttitudeSmootherNode::report(Report& r) const {
  r.count("samples smoothed", static_cast<std::int64_t>(smoother_.size()));
  r.count("memory, kB",
          static_cast<std::int64_t>(smoother_.size() * AttitudeSmoother::kBytesPerSample / 1024),
          "buffered samples and estimates");
  if (missing_gyro_ > 0) r.count("gyro missing or non-finite", missing_gyro_, "skipped");
  if (rejected_ > 0) r.count("gyro beyond gyro_max", rejected_, "skipped");
  if (missing_accel_ > 0) r.count("accel missing or non-finite", missing_accel_);
  clock_.report(r);
}

}  // namespace fusegraph::attitude

FUSEGRAPH_REGISTER_NODE(fusegraph::attitude::AttitudeSmootherNode, "attitude_smoother",
                        "6D attitude over a whole recording: forward-backward smoother of "
                        "attitude_filter (offline, two passes)");
