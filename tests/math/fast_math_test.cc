// fusegraph/math/fast_math.hpp against the library functions it replaces on the hot path:
// std::atan2, rotation::matrix_to_euler, rotation::tilt_from_specific_force,
// rotation::propagate_attitude, rotation::roll_pitch_trig, and the tilt innovation formed from
// angles.
#include "fusegraph/math/fast_math.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numbers>
#include <random>

#include "fusegraph/math/rotation.hpp"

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

TEST(FastMath, RollPitchSinCosAndTiltInnovationMatchTheAngles) {
  // Random attitudes (pitch up to 89.9°) and accelerometer tilts: roll_pitch_sincos equals the
  // sin/cos of matrix_to_euler's angles, and tilt_minus_roll_pitch equals tilt(f) − (θ1, θ2)
  // with the roll difference wrapped, formed the long way with std::atan2.
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u(-3.14, 3.14), up(-1.569, 1.569), g(2.0, 20.0);
  std::normal_distribution<double> small(0.0, 0.05);
  for (int i = 0; i < 100000; ++i) {
    const Eigen::Vector3d e(u(rng), up(rng), u(rng));
    const Eigen::Quaterniond q = rotation::euler_to_quaternion<double>(e);
    const fast_math::ZyxEntries r = fast_math::zyx_entries(q);
    const Eigen::Vector3d angles = rotation::quaternion_to_euler<double>(q);
    rotation::RollPitchTrig<double> t;
    double inv_c2 = 0.0;
    ASSERT_TRUE(fast_math::roll_pitch_sincos(r, &t, &inv_c2));
    ASSERT_NEAR(inv_c2 * std::cos(angles(1)), 1.0, 1e-12);
    ASSERT_NEAR(t.s1, std::sin(angles(0)), 1e-12);
    ASSERT_NEAR(t.c1, std::cos(angles(0)), 1e-12);
    ASSERT_NEAR(t.s2, std::sin(angles(1)), 1e-15);
    ASSERT_NEAR(t.c2, std::cos(angles(1)), 1e-12);
    // Half the samples near the attitude (the filter's case), half anywhere.
    const Eigen::Vector3d tilt_angles =
        i % 2 ? Eigen::Vector3d(e(0) + small(rng), std::clamp(e(1) + small(rng), -1.57, 1.57), 0)
              : Eigen::Vector3d(u(rng), up(rng), 0.0);
    const Eigen::Vector3d f = g(rng) * rotation::gravity_direction<double>(tilt_angles);
    Eigen::Vector2d got;
    ASSERT_TRUE(fast_math::tilt_minus_roll_pitch(f, r, t, &got(0), &got(1)));
    const Eigen::Vector2d tilt = rotation::tilt_from_specific_force<double>(f);
    EXPECT_NEAR(got(0), rotation::wrap_angle(tilt(0) - angles(0)), 2e-14) << e.transpose();
    EXPECT_NEAR(got(1), tilt(1) - angles(1), 2e-14) << e.transpose();
  }
  // The clamp at ±89° uses libm's sin and cos of kMaxPitch.
  double steep_inv = 0.0;
  const auto steep = fast_math::clamp_pitch({0.0, 1.0, 1.0, 0.0}, &steep_inv);
  EXPECT_EQ(steep.s2, std::sin(rotation::kMaxPitch));
  EXPECT_EQ(steep.c2, std::cos(rotation::kMaxPitch));
  EXPECT_EQ(steep_inv, 1.0 / std::cos(rotation::kMaxPitch));
  // Gimbal lock: no roll from the last row; f along x: no tilt roll.
  const Eigen::Quaterniond lock =
      rotation::euler_to_quaternion<double>(Eigen::Vector3d(0.3, std::numbers::pi / 2, 0.0));
  rotation::RollPitchTrig<double> t;
  double inv_c2;
  EXPECT_FALSE(fast_math::roll_pitch_sincos(fast_math::zyx_entries(lock), &t, &inv_c2));
  const fast_math::ZyxEntries level = fast_math::zyx_entries(Eigen::Quaterniond::Identity());
  ASSERT_TRUE(fast_math::roll_pitch_sincos(level, &t, &inv_c2));
  Eigen::Vector2d e(7.0, 7.0);
  EXPECT_FALSE(
      fast_math::tilt_minus_roll_pitch(Eigen::Vector3d(9.81, 0, 0), level, t, &e(0), &e(1)));
  EXPECT_EQ(e, Eigen::Vector2d(7.0, 7.0));
}

}  // namespace
