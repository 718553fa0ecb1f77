// Running mean and variance of a vector signal (Welford), for estimating noise levels and initial
// states from a start-up rest period (ALGORITHM §5.4/§5.5 "Initialisation", §13.1 "noise levels
// from the sensor, not from §5.7"). Used by the filters' `init_from_rest_s` option.
//
//   RestStatistics<3> acc;
//   acc.add(a);                 // per sample, no allocation; non-finite samples are ignored
//   acc.mean(); acc.variance(); // per-component sample variance (n − 1 in the denominator)
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace fusegraph {

template <int N>
class RestStatistics {
 public:
  using Vector = Eigen::Matrix<double, N, 1>;

  void clear() {
    count_ = 0;
    mean_.setZero();
    m2_.setZero();
  }
  /// Adds a sample; returns false (and ignores it) if it is not finite.
  bool add(const Vector& x) {
    if (!x.allFinite()) return false;
    ++count_;
    const Vector delta = x - mean_;
    mean_ += delta / static_cast<double>(count_);
    m2_ += delta.cwiseProduct(x - mean_);
    return true;
  }
  std::int64_t count() const { return count_; }
  const Vector& mean() const { return mean_; }
  /// Per-component sample variance; zero with fewer than two samples.
  Vector variance() const {
    if (count_ < 2) return Vector::Zero();
    return m2_ / static_cast<double>(count_ - 1);
  }

 private:
  std::int64_t count_ = 0;
  Vector mean_ = Vector::Zero();
  Vector m2_ = Vector::Zero();
};

/// Whether start-up statistics can be rest (issue 13 item 7: a log that starts in motion must not
/// be learnt as rest, its motion as gyro bias). Bounds far above sensor noise and far below
/// motion: every accelerometer axis's std under `accel_std` (m/s²), every gyro axis's std under
/// `gyro_std` and the mean rate under `gyro_mean` (rad/s; a slow steady turn is not a bias).
struct RestCriteria {
  double accel_std = 0.5;   // m/s²: walking gives 1–3, MEMS noise 0.01–0.05
  double gyro_std = 0.035;  // rad/s (2 °/s): MEMS noise per sample 1e-3–5e-3
  double gyro_mean = 0.1;   // rad/s (5.7 °/s): above any MEMS gyro's bias after turn-on
};

inline bool looks_like_rest(const RestStatistics<3>& accel, const RestStatistics<3>* gyro,
                            const RestCriteria& c = {}) {
  if (accel.count() < 2) return false;
  if ((accel.variance().array() > c.accel_std * c.accel_std).any()) return false;
  if (gyro == nullptr || gyro->count() < 2) return true;
  return (gyro->variance().array() <= c.gyro_std * c.gyro_std).all() &&
         gyro->mean().norm() <= c.gyro_mean;
}

}  // namespace fusegraph
