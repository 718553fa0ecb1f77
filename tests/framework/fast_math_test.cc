// fusegraph/fast_math.hpp against the library functions it replaces on the hot path: std::atan2,
// rotation::matrix_to_euler, rotation::tilt_from_specific_force, rotation::propagate_attitude.
#include "fusegraph/fast_math.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>

#include "fusegraph/rotation.hpp"

namespace {

using namespace fusegraph;

// Distance in units in the last place between two finite doubles of the same sign.
std::int64_t ulp_distance(double a, double b) {
  if (a == b) return 0;
  std::int64_t ia, ib;
  std::memcpy(&ia, &a, sizeof a);
  std::memcpy(&ib, &b, sizeof b);
  if ((ia < 0) != (ib < 0)) return std::numeric_limits<std::int64_t>::max();
  return ia > ib ? ia - ib : ib - ia;
}

TEST(FastAtan2, WithinTwoUlpOfStdOverAllQuadrantsAndScales) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-40, 40);
  std::int64_t worst = 0;
  for (int i = 0; i < 1000000; ++i) {
    const double y = std::ldexp(unit(rng), exponent(rng));
    const double x = std::ldexp(unit(rng), exponent(rng));
    const double expected = std::atan2(y, x);
    const double got = fast_math::atan2(y, x);
    const std::int64_t d = ulp_distance(got, expected);
    worst = std::max(worst, d);
    ASSERT_LE(d, 2) << "y = " << y << ", x = " << x;
  }
  RecordProperty("worst_ulp", static_cast<int>(worst));
  std::printf("fast_math::atan2: worst distance to std::atan2 = %d ulp\n", static_cast<int>(worst));
}

TEST(FastAtan2, NearTableNodesAndOctantEdges) {
  // Ratios at and around k/16 (table switch points k ± 1/32) and the diagonal |y| = |x|.
  for (int k = 0; k <= 32; ++k) {
    for (double eps : {-1e-12, -1e-16, 0.0, 1e-16, 1e-12}) {
      const double t = k / 32.0 + eps;
      if (t <= 0.0) continue;
      for (double sy : {1.0, -1.0})
        for (double sx : {1.0, -1.0}) {
          EXPECT_LE(ulp_distance(fast_math::atan2(sy * t, sx), std::atan2(sy * t, sx)), 2);
          EXPECT_LE(ulp_distance(fast_math::atan2(sx, sy * t), std::atan2(sx, sy * t)), 2);
        }
    }
  }
}

TEST(FastAtan2, SpecialValuesAreTheLibrarys) {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double tiny = std::numeric_limits<double>::denorm_min();
  const double values[] = {0.0, -0.0, 1.0, -1.0, inf, -inf, tiny, -tiny, 1e-300, 1e300};
  for (double y : values)
    for (double x : values) {
      const double expected = std::atan2(y, x);
      const double got = fast_math::atan2(y, x);
      EXPECT_EQ(std::signbit(got), std::signbit(expected)) << y << ", " << x;
      EXPECT_LE(ulp_distance(std::abs(got), std::abs(expected)), 2) << y << ", " << x;
    }
  EXPECT_TRUE(std::isnan(fast_math::atan2(nan, 1.0)));
  EXPECT_TRUE(std::isnan(fast_math::atan2(1.0, nan)));
}

TEST(FastMath, EulerTiltAndPropagationMatchRotation) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> angle(-3.1, 3.1), pitch(-1.55, 1.55), rate(-25.0, 25.0);
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector3d e(angle(rng), pitch(rng), angle(rng));
    const Eigen::Matrix3d r = rotation::euler_to_matrix<double>(e);
    const Eigen::Vector3d expected = rotation::matrix_to_euler<double>(r);
    const Eigen::Vector3d got = fast_math::matrix_to_euler(r);
    for (int c = 0; c < 3; ++c) EXPECT_LE(ulp_distance(got(c), expected(c)), 2) << e.transpose();

    const Eigen::Vector3d f = 9.81 * rotation::gravity_direction<double>(e);
    const Eigen::Vector2d tilt = fast_math::tilt_from_specific_force(f);
    const Eigen::Vector2d tilt_ref = rotation::tilt_from_specific_force<double>(f);
    EXPECT_LE(ulp_distance(tilt(0), tilt_ref(0)), 2);
    EXPECT_LE(ulp_distance(tilt(1), tilt_ref(1)), 2);

    // Rates up to 25 rad/s at 200 Hz: both the series branch (|ω|T < 0.1) and the fallback.
    const Eigen::Quaterniond q = rotation::euler_to_quaternion<double>(e);
    const Eigen::Vector3d w(rate(rng), rate(rng), rate(rng));
    const Eigen::Quaterniond a = fast_math::propagate_attitude(q, w, 0.005);
    const Eigen::Quaterniond b = rotation::propagate_attitude<double>(q, w, 0.005);
    EXPECT_LT((a.coeffs() - b.coeffs()).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_NEAR(a.norm(), 1.0, 1e-15);
  }
  // Gimbal lock follows matrix_to_euler's rule (yaw 0, roll takes the rest).
  const Eigen::Matrix3d lock =
      rotation::euler_to_matrix<double>(Eigen::Vector3d(0.3, std::numbers::pi / 2, -0.2));
  const Eigen::Vector3d ref = rotation::matrix_to_euler<double>(lock);
  const Eigen::Vector3d fast = fast_math::matrix_to_euler(lock);
  EXPECT_NEAR((fast - ref).cwiseAbs().maxCoeff(), 0.0, 1e-15);
}

TEST(FastMath, SmallRotationSeriesIsExactToRounding) {
  // A 1e-3 rad rotation about a fixed axis, composed 1000 times: exactly 1 rad about that axis.
  const Eigen::Vector3d axis = Eigen::Vector3d(1.0, -2.0, 0.5).normalized();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (int i = 0; i < 1000; ++i) q = fast_math::propagate_attitude(q, axis * 0.2, 0.005);
  const Eigen::Quaterniond expected(Eigen::AngleAxisd(1.0, axis));
  EXPECT_LT((q.coeffs() - expected.coeffs()).cwiseAbs().maxCoeff(), 1e-14);
}

}  // namespace
