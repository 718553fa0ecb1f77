// Evaluation metrics against closed forms (framework/evaluate, data/README.md BROAD metric).
#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "fusegraph/eval/metrics.hpp"
#include "fusegraph/math/rotation.hpp"

namespace fusegraph::eval {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Quaterniond about(const Eigen::Vector3d& axis, double angle) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis.normalized()));
}

Eigen::Quaterniond random_orientation(std::mt19937_64& rng) {
  std::normal_distribution<double> n;
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
}

TEST(EvalMetrics, BroadErrorOfKnownWorldFrameRotations) {
  std::mt19937_64 rng(1);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Quaterniond truth = random_orientation(rng);
    // q_est = q_err ⊗ q_true: a 5° world-frame error about x is pure inclination...
    BroadError e = broad_error(about(Eigen::Vector3d::UnitX(), 5 * kDeg) * truth, truth);
    EXPECT_NEAR(e.inclination, 5 * kDeg, 1e-9);
    EXPECT_NEAR(e.heading, 0.0, 1e-9);
    EXPECT_NEAR(e.total, 5 * kDeg, 1e-9);
    // ...about z pure heading...
    e = broad_error(about(Eigen::Vector3d::UnitZ(), -5 * kDeg) * truth, truth);
    EXPECT_NEAR(e.inclination, 0.0, 1e-7);
    EXPECT_NEAR(e.heading, 5 * kDeg, 1e-9);
    EXPECT_NEAR(e.total, 5 * kDeg, 1e-9);
    // ...and heading a then inclination b: cos(total/2) = cos(a/2)·cos(b/2).
    const double a = 30 * kDeg, b = 12 * kDeg;
    const Eigen::Quaterniond err =
        about(Eigen::Vector3d::UnitZ(), a) * about(Eigen::Vector3d(1, 2, 0), b);
    e = broad_error(err * truth, truth);
    EXPECT_NEAR(e.inclination, b, 1e-9);
    EXPECT_NEAR(e.heading, a, 1e-9);
    EXPECT_NEAR(e.total, 2 * std::acos(std::cos(a / 2) * std::cos(b / 2)), 1e-9);
    // Sign invariance: −q is the same rotation.
    const BroadError f = broad_error(Eigen::Quaterniond(-(err * truth).coeffs()), truth);
    EXPECT_NEAR(f.inclination, b, 1e-9);
    EXPECT_NEAR(f.heading, a, 1e-9);
  }
  // A body-frame tilt error is not a world-frame one once the sensor is yawed: inclination
  // is still the tilt angle (the tilt axis is horizontal in the world), heading stays 0.
  const Eigen::Quaterniond truth = about(Eigen::Vector3d::UnitZ(), 1.0);
  const BroadError e = broad_error(truth * about(Eigen::Vector3d::UnitY(), 7 * kDeg), truth);
  EXPECT_NEAR(e.inclination, 7 * kDeg, 1e-9);
  EXPECT_NEAR(e.heading, 0.0, 1e-7);
}

TEST(EvalMetrics, BroadFormulasAsWrittenInTheDataReadme) {
  // The implementation uses atan2 forms; compare with the README's acos/atan forms literally.
  std::mt19937_64 rng(2);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Quaterniond a = random_orientation(rng), b = random_orientation(rng);
    const Eigen::Quaterniond e = a * b.conjugate();
    const double w = e.w(), z = e.z();
    const BroadError r = broad_error(a, b);
    EXPECT_NEAR(r.inclination, 2 * std::acos(std::min(1.0, std::sqrt(w * w + z * z))), 1e-7);
    EXPECT_NEAR(r.heading, 2 * std::atan(std::abs(z / w)), 1e-9);
    EXPECT_NEAR(r.total, 2 * std::acos(std::abs(w)), 1e-7);
  }
  // Near zero the acos form is noisy; the result here is exact to rounding.
  const Eigen::Quaterniond tiny(Eigen::AngleAxisd(1e-9, Eigen::Vector3d::UnitX()));
  EXPECT_NEAR(broad_error(tiny, Eigen::Quaterniond::Identity()).inclination, 1e-9, 1e-18);
}

TEST(EvalMetrics, EulerErrorsWrapAndRmseIsTheQuadraticMean) {
  OrientationErrors errors;
  // Yaw 179° vs −179°: 2° of error, not 358°.
  const Eigen::Quaterniond truth = rotation::euler_to_quaternion<double>({0.0, 0.0, -179 * kDeg});
  errors.add(rotation::euler_to_quaternion<double>({3 * kDeg, 0.0, 179 * kDeg}), truth);
  errors.add(rotation::euler_to_quaternion<double>({-4 * kDeg, 0.0, 179 * kDeg}), truth);
  EXPECT_NEAR(errors.yaw.rms(), 2 * kDeg, 1e-9);
  EXPECT_NEAR(errors.yaw.max_abs(), 2 * kDeg, 1e-9);
  EXPECT_NEAR(errors.roll.rms(), std::sqrt((9.0 + 16.0) / 2) * kDeg, 1e-9);
  EXPECT_NEAR(errors.roll.max_abs(), 4 * kDeg, 1e-9);
  EXPECT_NEAR(errors.pitch.rms(), 0.0, 1e-12);
  EXPECT_EQ(errors.roll.count(), 2);
  EXPECT_TRUE(std::isnan(RunningRms().rms()));
}

TEST(EvalMetrics, DetectionScores) {
  DetectionCounts c;
  for (int i = 0; i < 80; ++i) c.add(true, true);    // TP
  for (int i = 0; i < 20; ++i) c.add(true, false);   // FP
  for (int i = 0; i < 40; ++i) c.add(false, true);   // FN
  for (int i = 0; i < 60; ++i) c.add(false, false);  // TN
  EXPECT_DOUBLE_EQ(c.precision(), 0.8);
  EXPECT_DOUBLE_EQ(c.recall(), 80.0 / 120.0);
  EXPECT_NEAR(c.f1(), 2 * 0.8 * (2.0 / 3) / (0.8 + 2.0 / 3), 1e-15);
  EXPECT_EQ(c.count(), 200);
  EXPECT_TRUE(std::isnan(DetectionCounts().precision()));
}

TEST(EvalMetrics, ChiSquareAgainstClosedForms) {
  for (double x : {0.01, 0.5, 1.0, 3.84, 10.0, 40.0}) {
    EXPECT_NEAR(chi2_cdf(x, 1), std::erf(std::sqrt(x / 2)), 1e-13) << x;  // dof 1
    EXPECT_NEAR(chi2_cdf(x, 2), 1.0 - std::exp(-x / 2), 1e-13) << x;      // dof 2
    // dof 4: 1 − e^(−x/2)(1 + x/2)
    EXPECT_NEAR(chi2_cdf(x, 4), 1.0 - std::exp(-x / 2) * (1 + x / 2), 1e-13) << x;
  }
  for (double p : {0.025, 0.5, 0.95, 0.975}) {
    EXPECT_NEAR(chi2_quantile(p, 2), -2.0 * std::log(1.0 - p), 1e-9) << p;
  }
  EXPECT_NEAR(chi2_quantile(0.95, 1), 3.841458820694124, 1e-9);  // tables
  EXPECT_NEAR(chi2_quantile(0.95, 3), 7.814727903251178, 1e-9);
  EXPECT_NEAR(chi2_quantile(0.975, 10), 20.48317735080739, 1e-8);
}

TEST(EvalMetrics, NisOfAConsistentFilterIsInsideTheBandNinetyFivePercentOfTheTime) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n;
  for (int dof : {1, 2, 4}) {
    NisStatistics consistent(dof), overconfident(dof);
    for (int i = 0; i < 40000; ++i) {
      double nis = 0.0;
      for (int k = 0; k < dof; ++k) nis += std::pow(n(rng), 2);
      consistent.add(nis);
      overconfident.add(4.0 * nis);  // S four times too small
    }
    EXPECT_NEAR(consistent.mean(), dof, 0.05 * dof);
    EXPECT_NEAR(consistent.fraction_inside(), 0.95, 0.005);  // binomial std 0.0011
    EXPECT_NEAR(overconfident.mean(), 4.0 * dof, 0.2 * dof);
    EXPECT_LT(overconfident.fraction_inside(), 0.8);
  }
}

}  // namespace
}  // namespace fusegraph::eval
