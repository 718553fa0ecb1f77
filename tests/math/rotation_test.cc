// Tests of fusegraph/math/rotation.hpp against independent references: Eigen's AngleAxis
// composition, closed-form rotations, finite differences (ALGORITHM §1, §9).
#include "fusegraph/math/rotation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace {

using namespace fusegraph::rotation;
using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector2d;
using Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;
constexpr double kG = 9.81;

Vector3d random_euler(std::mt19937_64& rng, double max_pitch = 1.5) {
  std::uniform_real_distribution<double> angle(-kPi + 1e-3, kPi - 1e-3);
  std::uniform_real_distribution<double> pitch(-max_pitch, max_pitch);
  return Vector3d(angle(rng), pitch(rng), angle(rng));
}

TEST(Rotation, MatrixIsZyxCompositionOfAxisRotations) {
  std::mt19937_64 rng(1);
  for (int i = 0; i < 200; ++i) {
    const Vector3d e = random_euler(rng);
    const Matrix3d ref =
        (Eigen::AngleAxisd(e[2], Vector3d::UnitZ()) * Eigen::AngleAxisd(e[1], Vector3d::UnitY()) *
         Eigen::AngleAxisd(e[0], Vector3d::UnitX()))
            .toRotationMatrix();
    EXPECT_LT((euler_to_matrix<double>(e) - ref).norm(), 1e-14);
  }
}

TEST(Rotation, EulerMatrixQuaternionRoundTrips) {
  std::mt19937_64 rng(2);
  for (int i = 0; i < 500; ++i) {
    const Vector3d e = random_euler(rng);
    const Matrix3d r = euler_to_matrix<double>(e);
    EXPECT_LT((matrix_to_euler<double>(r) - e).norm(), 1e-12);
    const Quaterniond q = euler_to_quaternion<double>(e);
    EXPECT_TRUE(is_unit(q, 1e-14));
    EXPECT_GE(q.w(), 0.0);
    EXPECT_LT((q.toRotationMatrix() - r).norm(), 1e-14);
    EXPECT_LT((quaternion_to_euler<double>(q) - e).norm(), 1e-12);
    const Eigen::Vector4d wxyz = to_wxyz(q);
    EXPECT_DOUBLE_EQ(wxyz[0], q.w());
    EXPECT_DOUBLE_EQ(wxyz[3], q.z());
    const Quaterniond back = from_wxyz<double>(wxyz);
    EXPECT_LT((back.coeffs() - q.coeffs()).norm(), 1e-15);
    // −q is the same rotation; to_wxyz picks w ≥ 0.
    const Quaterniond neg(-q.w(), -q.x(), -q.y(), -q.z());
    EXPECT_LT((to_wxyz(neg) - wxyz).norm(), 1e-15);
  }
}

TEST(Rotation, GimbalLockStillReproducesTheMatrix) {
  for (double pitch : {kPi / 2, -kPi / 2}) {
    const Vector3d e(0.3, pitch, -0.7);
    const Matrix3d r = euler_to_matrix<double>(e);
    const Vector3d back = matrix_to_euler<double>(r);
    EXPECT_DOUBLE_EQ(back[2], 0.0);
    EXPECT_LT((euler_to_matrix<double>(back) - r).norm(), 1e-7);
  }
}

TEST(Rotation, EulerRateMatrixTimesInverseIsIdentity) {
  std::mt19937_64 rng(3);
  for (int i = 0; i < 500; ++i) {
    const Vector3d e = random_euler(rng, 1.56);
    const Matrix3d prod = euler_rate_matrix<double>(e) * euler_rate_matrix_inverse<double>(e);
    EXPECT_LT((prod - Matrix3d::Identity()).norm(), 1e-10) << e.transpose();
  }
  // Also past the clamp: both sides use 89°, so the identity still holds and E stays finite.
  const Vector3d lock(0.4, kPi / 2, 0.0);
  const Matrix3d e = euler_rate_matrix<double>(lock);
  EXPECT_TRUE(e.allFinite());
  EXPECT_LT((e * euler_rate_matrix_inverse<double>(lock) - Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_NEAR(e(2, 2), std::cos(0.4) / std::cos(kMaxPitch), 1e-12);
  EXPECT_EQ((euler_rate_rows_12<double>(lock) - e.topRows<2>()).norm(), 0.0);
  EXPECT_EQ((euler_rate_row_3<double>(lock) - e.row(2)).norm(), 0.0);
}

// θ̇ = E(θ)·ω must agree with the derivative of the Euler angles of R(t) with Ṙ = R[ω]×.
TEST(Rotation, EulerRateMatrixMatchesFiniteDifferenceOfKinematics) {
  std::mt19937_64 rng(4);
  const double h = 1e-6;
  for (int i = 0; i < 100; ++i) {
    const Vector3d e = random_euler(rng, 1.3);
    const Vector3d w(0.3, -0.8, 1.1);
    const Matrix3d r = euler_to_matrix<double>(e);
    const Vector3d ep =
        matrix_to_euler<double>(Matrix3d(r * Eigen::AngleAxisd(w.norm() * h, w.normalized())));
    const Vector3d em =
        matrix_to_euler<double>(Matrix3d(r * Eigen::AngleAxisd(-w.norm() * h, w.normalized())));
    Vector3d rate = ep - em;
    for (int j = 0; j < 3; ++j) rate[j] = wrap_angle(rate[j]);
    rate /= 2 * h;
    EXPECT_LT((rate - euler_rate_matrix<double>(e) * w).norm(), 1e-6);
  }
}

TEST(Rotation, TiltOfGravityDirectionRecoversRollAndPitch) {
  std::mt19937_64 rng(5);
  for (int i = 0; i < 500; ++i) {
    const Vector3d e = random_euler(rng, 1.55);
    const Vector3d f = kG * gravity_direction<double>(e);
    // u(θ) is Rᵀ·e_z: the world "up" seen in the sensor frame.
    EXPECT_LT((f - kG * euler_to_matrix<double>(e).transpose() * Vector3d::UnitZ()).norm(), 1e-13);
    const Vector2d t = tilt_from_specific_force<double>(f);
    EXPECT_NEAR(t[0], e[0], 1e-12);
    EXPECT_NEAR(t[1], e[1], 1e-12);
  }
  // Flat and at rest: +g on z.
  const Vector2d flat = tilt_from_specific_force<double>(Vector3d(0, 0, kG));
  EXPECT_EQ(flat[0], 0.0);
  EXPECT_EQ(flat[1], 0.0);
  // Nose up 30° (positive pitch about y): x axis tilts up, so f1 = −g sin 30°.
  const Vector2d nose_up =
      tilt_from_specific_force<double>(Vector3d(-kG * 0.5, 0, kG * std::sqrt(3) / 2));
  EXPECT_NEAR(nose_up[1], kPi / 6, 1e-14);
}

TEST(Rotation, TiltJacobianEqualsCentralFiniteDifferences) {
  std::mt19937_64 rng(6);
  const double h = 1e-5;
  for (int i = 0; i < 300; ++i) {
    const Vector3d e = random_euler(rng, 1.4);
    const Vector3d f = kG * gravity_direction<double>(e);
    Eigen::Matrix<double, 2, 3> fd;
    for (int j = 0; j < 3; ++j) {
      Vector3d d = Vector3d::Zero();
      d[j] = h;
      fd.col(j) = (tilt_from_specific_force<double>(Vector3d(f + d)) -
                   tilt_from_specific_force<double>(Vector3d(f - d))) /
                  (2 * h);
    }
    const Eigen::Matrix<double, 2, 3> j = tilt_jacobian<double>(e, kG);
    EXPECT_LT((j - fd).cwiseAbs().maxCoeff(), 1e-7) << "at " << e.transpose();
  }
  // Beyond the clamp the Jacobian is held at 89° and stays finite.
  const auto held = tilt_jacobian<double>(Vector3d(0.1, kPi / 2, 0), kG);
  const auto at89 = tilt_jacobian<double>(Vector3d(0.1, kMaxPitch, 0), kG);
  EXPECT_TRUE(held.allFinite());
  EXPECT_EQ((held - at89).norm(), 0.0);
}

TEST(Rotation, ExactPropagationMatchesConstantRateClosedForm) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0, 3.0);
  for (int i = 0; i < 50; ++i) {
    const Quaterniond q0 = euler_to_quaternion<double>(random_euler(rng));
    const Vector3d w(n(rng), n(rng), n(rng));
    const double dt = 0.005;
    const int steps = 400;
    Quaterniond q = q0;
    for (int k = 0; k < steps; ++k) q = propagate_attitude<double>(q, w, dt);
    // R(t) = R0 · exp([ω]× t) for a constant body rate (Rodrigues, via Eigen's AngleAxis).
    const double t = dt * steps;
    const Matrix3d ref =
        q0.toRotationMatrix() * Eigen::AngleAxisd(w.norm() * t, w.normalized()).toRotationMatrix();
    EXPECT_LT((q.toRotationMatrix() - ref).norm(), 1e-11);
    EXPECT_TRUE(is_unit(q, 1e-14));
  }
}

TEST(Rotation, QuaternionExpSmallAngleSeriesIsContinuous) {
  for (double a : {1e-2, 1e-4, 1.0001e-4, 9.999e-5, 1e-7, 0.0}) {
    const Vector3d phi = a * Vector3d(0.6, -0.8, 0.0);
    const Quaterniond q = quaternion_exp<double>(phi);
    const double angle = phi.norm();
    EXPECT_NEAR(q.w(), std::cos(angle / 2), 1e-16);
    const Vector3d v = angle > 0 ? Vector3d(std::sin(angle / 2) * phi / angle) : Vector3d::Zero();
    EXPECT_LT((q.vec() - v).norm(), 1e-17);
  }
}

TEST(Rotation, WrapAngleAndNormalisation) {
  EXPECT_NEAR(wrap_angle(3 * kPi / 2), -kPi / 2, 1e-15);
  EXPECT_NEAR(wrap_angle(-3 * kPi / 2), kPi / 2, 1e-15);
  EXPECT_NEAR(wrap_angle(kPi), kPi, 1e-15);
  EXPECT_NEAR(wrap_angle(-kPi), kPi, 1e-15);
  EXPECT_NEAR(wrap_angle(0.25 + 20 * kPi), 0.25, 1e-13);
  Quaterniond q(2, 0, 0, 0);
  EXPECT_TRUE(normalize_checked(q));
  EXPECT_DOUBLE_EQ(q.w(), 1.0);
  Quaterniond zero(0, 0, 0, 0);
  EXPECT_FALSE(normalize_checked(zero));
  Quaterniond bad(std::nan(""), 0, 0, 0);
  EXPECT_FALSE(normalize_checked(bad));
  EXPECT_TRUE(std::isnan(bad.w()));  // left untouched
}

TEST(Rotation, SkewIsCrossProduct) {
  const Vector3d a(1, -2, 3), b(-0.5, 4, 2);
  EXPECT_LT((skew<double>(a) * b - a.cross(b)).norm(), 1e-15);
}

}  // namespace
