// Frozen-sensor test, shared by the estimators (attitude_filter, extended_kalman_filter,
// gravity_monitor; issue 13 item 3, ALGORITHM §13 lesson 3: the dangerous failures are the ones a
// model reads as plausible). A stalled bus returns the IMU's last registers: every gyro and
// accelerometer channel repeats bit for bit, which looks exactly like rest with a biased gyro. A
// noisy sensor never repeats all six channels over many samples (dev BROAD: runs of at most 5
// samples, 17 ms); noise-free synthetic data does, so 0 turns the test off.
//
// Time is counted in sample periods, not in samples and not from the stamps of the frozen rows
// (a stalled sensor's stamps may be as wrong as its readings): each reading identical to the one
// before adds `period` seconds (the caller's nominal sample period, its running median dt; the
// sample's own dt where there is none yet). The readings are frozen from the one at which the
// repeats cover stuck_s, to half a period (n repeats of period T cover n·T, so rounding never
// decides: at 100 Hz, stuck_s = 0.1 s is the 10th repeat), until the first reading that differs,
// which ended() reports (the sensor is back; the time of the frozen run is lost to it).
//
// Invariants: frozen() only while every reading since the run began has been identical; no
// allocation; NaN readings are never "identical" (NaN ≠ NaN), so they end a run.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace fusegraph {

class FrozenSensor {
 public:
  /// `stuck_s`: s of identical readings that make a frozen sensor (≤ 0: off).
  explicit FrozenSensor(double stuck_s = 0.0) : stuck_s_(stuck_s) {}

  bool enabled() const { return stuck_s_ > 0.0; }
  double stuck_s() const { return stuck_s_; }

  /// Forgets the last reading and the counts.
  void reset() {
    have_last_ = frozen_ = ended_ = false;
    repeat_ = 0.0;
    runs_ = samples_ = 0;
  }

  /// One reading (gyro rad/s, accelerometer m/s²) and the period it covers (s, ≥ 0). Returns
  /// frozen(). Always false when off.
  bool update(const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel, double period) {
    ended_ = false;
    if (!enabled()) return false;
    const bool same = have_last_ && gyro == last_gyro_ && accel == last_accel_;
    last_gyro_ = gyro;
    last_accel_ = accel;
    have_last_ = true;
    if (!same) {
      ended_ = frozen_;
      frozen_ = false;
      repeat_ = 0.0;
      return false;
    }
    repeat_ += period;
    if (!frozen_ && repeat_ >= stuck_s_ - 0.5 * period) {
      frozen_ = true;
      ++runs_;
    }
    if (frozen_) ++samples_;
    return frozen_;
  }

  /// Whether the last reading was part of a frozen run.
  bool frozen() const { return frozen_; }
  /// Whether the last reading was the first fresh one after a frozen run.
  bool ended() const { return ended_; }
  /// s of repeats in the current run (0 after a fresh reading).
  double repeat_time() const { return repeat_; }
  /// Frozen runs begun, and readings found frozen, since reset().
  std::int64_t runs() const { return runs_; }
  std::int64_t samples() const { return samples_; }

 private:
  double stuck_s_;
  Eigen::Vector3d last_gyro_ = Eigen::Vector3d::Zero(), last_accel_ = Eigen::Vector3d::Zero();
  bool have_last_ = false, frozen_ = false, ended_ = false;
  double repeat_ = 0.0;
  std::int64_t runs_ = 0, samples_ = 0;
};

}  // namespace fusegraph
