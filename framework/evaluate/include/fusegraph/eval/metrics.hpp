// Error metrics of an orientation estimate against ground truth.
//
// BROAD metric (Laidig et al. 2021, exactly as ../shared/data/README.md defines it): with
// orientations sensor→world (ENU), the error in the world frame is q_err = q_est ⊗ q_true*, and
//   inclination = 2·acos(√(w² + z²)),  heading = 2·atan(|z / w|),  total = 2·acos(|w|)
// (w, z of q_err; all sign-invariant). A trial's figure is the RMSE (degrees) over the samples with
// movement = 1 and ground truth present; a group's figure is the mean of its trials' RMSEs.
// Inclination needs no heading alignment, so a 6D filter is scored on it.
// Euler errors: roll, pitch, yaw differences wrapped to (−π, π], RMSE and maximum |error|.
// Quasi-static detection (ALGORITHM §8.2 C4): QRI against true labels; positive = quasi-static.
// Filter consistency (§8.2 C2): mean NIS (expected: the measurement dimension m) and the fraction
// of samples inside the two-sided χ²_m band of the chosen confidence (expected: that confidence).
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <limits>

namespace fusegraph::eval {

/// The three BROAD error angles (rad) of one sample.
struct BroadError {
  double inclination = 0.0;
  double heading = 0.0;
  double total = 0.0;
};
BroadError broad_error(const Eigen::Quaterniond& q_est, const Eigen::Quaterniond& q_true);

/// Root mean square and maximum |x| of a stream of numbers.
class RunningRms {
 public:
  void add(double x) {
    sum2_ += x * x;
    max_abs_ = std::max(max_abs_, std::abs(x));
    ++count_;
  }
  std::int64_t count() const { return count_; }
  /// NaN when empty.
  double rms() const {
    return count_ > 0 ? std::sqrt(sum2_ / static_cast<double>(count_))
                      : std::numeric_limits<double>::quiet_NaN();
  }
  double max_abs() const {
    return count_ > 0 ? max_abs_ : std::numeric_limits<double>::quiet_NaN();
  }

 private:
  double sum2_ = 0.0, max_abs_ = 0.0;
  std::int64_t count_ = 0;
};

/// Orientation errors of the counted samples; all angles in rad.
class OrientationErrors {
 public:
  void add(const Eigen::Quaterniond& q_est, const Eigen::Quaterniond& q_true);
  RunningRms inclination, heading, total;  // BROAD
  RunningRms roll, pitch, yaw;             // ZYX Euler differences, wrapped
};

/// Confusion counts of a binary detector (positive = quasi-static).
struct DetectionCounts {
  std::int64_t true_positive = 0, false_positive = 0, true_negative = 0, false_negative = 0;
  void add(bool predicted, bool actual) {
    if (predicted) {
      ++(actual ? true_positive : false_positive);
    } else {
      ++(actual ? false_negative : true_negative);
    }
  }
  std::int64_t count() const {
    return true_positive + false_positive + true_negative + false_negative;
  }
  /// TP / (TP + FP); NaN when nothing was predicted positive.
  double precision() const { return ratio(true_positive, true_positive + false_positive); }
  /// TP / (TP + FN); NaN when there are no positives.
  double recall() const { return ratio(true_positive, true_positive + false_negative); }
  double f1() const {
    const double p = precision(), r = recall();
    return 2.0 * p * r / (p + r);
  }

 private:
  static double ratio(std::int64_t a, std::int64_t b) {
    return b > 0 ? static_cast<double>(a) / static_cast<double>(b)
                 : std::numeric_limits<double>::quiet_NaN();
  }
};

/// χ² distribution with `dof` degrees of freedom: CDF (regularised lower incomplete gamma
/// P(dof/2, x/2)) and its inverse (bisection to 1e-12 relative).
double chi2_cdf(double x, int dof);
double chi2_quantile(double p, int dof);

/// NIS consistency: mean and the fraction inside the two-sided χ²_dof band of `confidence`.
class NisStatistics {
 public:
  explicit NisStatistics(int dof = 2, double confidence = 0.95);
  void add(double nis) {
    sum_ += nis;
    inside_ += (nis >= lower_ && nis <= upper_) ? 1 : 0;
    ++count_;
  }
  int dof() const { return dof_; }
  double lower() const { return lower_; }
  double upper() const { return upper_; }
  std::int64_t count() const { return count_; }
  double mean() const { return count_ > 0 ? sum_ / static_cast<double>(count_) : std::nan(""); }
  double fraction_inside() const {
    return count_ > 0 ? static_cast<double>(inside_) / static_cast<double>(count_) : std::nan("");
  }

 private:
  int dof_;
  double lower_, upper_;
  double sum_ = 0.0;
  std::int64_t inside_ = 0, count_ = 0;
};

}  // namespace fusegraph::eval
