// ShockDetector (fusegraph/math/shock_detector.hpp): a high, narrow pulse of specific force is a
// shock and its bounds are handed over after quasi-static evidence has held `settle`; a wide
// pulse (the body's own motion) and a low one (a heel strike) are not.
#include "fusegraph/math/shock_detector.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace fusegraph {
namespace {

constexpr double kG = 9.81, kDt = 0.01;

// Feeds `n` samples of specific force g + extra along z, rate `w` about x, quasi-static flag qs;
// returns how many samples returned true.
int feed(ShockDetector& d, int n, double extra, double w, bool qs) {
  int handed = 0;
  for (int k = 0; k < n; ++k) {
    handed += d.update(Eigen::Vector3d(0, 0, kG + extra), Eigen::Vector3d(w, 0, 0), kDt,
                       Eigen::Vector2d(extra, 0.0), qs)
                  ? 1
                  : 0;
  }
  return handed;
}

TEST(ShockDetector, NarrowHighPulseIsHandedOverAfterSettle) {
  ShockDetector d(49.0, 0.05, 0.5, kG);
  EXPECT_EQ(feed(d, 10, 0.0, 0.1, true), 0);   // calm: nothing pending
  EXPECT_EQ(feed(d, 3, 80.0, 4.0, false), 0);  // 3 samples: 20 ms wide
  EXPECT_FALSE(d.pending());                   // not known to be a shock before it ends
  EXPECT_EQ(d.shocks(), 0);
  EXPECT_EQ(feed(d, 20, 0.0, 0.1, false), 0);  // ended, but no quasi-static evidence
  EXPECT_EQ(d.shocks(), 1);
  EXPECT_TRUE(d.pending());
  // Quasi-static from now: handed over on the sample at which 0.5 s of it has accumulated.
  EXPECT_EQ(feed(d, 49, 0.0, 0.1, true), 0);
  EXPECT_EQ(feed(d, 1, 0.0, 0.1, true), 1);
  EXPECT_FALSE(d.pending());
  EXPECT_NEAR(d.rotation(), 3 * 4.0 * kDt, 1e-12);  // θ = Σ‖ω‖dt over the pulse
  // Δv: the pulse's 3 × 80 × 0.01 m/s, plus g·θ·t over the 0.7 s from its end to the hand-over.
  EXPECT_NEAR(d.velocity(), 3 * 80.0 * kDt + kG * d.rotation() * 0.7, 1e-9);
  EXPECT_EQ(feed(d, 100, 0.0, 0.1, true), 0);  // nothing more
}

TEST(ShockDetector, WidePulseIsMotionAndLowPulseIsNoShock) {
  ShockDetector d(49.0, 0.05, 0.5, kG);
  feed(d, 10, 60.0, 1.0, false);  // 90 ms above half height: motion
  feed(d, 1, 0.0, 0.0, true);
  EXPECT_EQ(d.shocks(), 0);
  EXPECT_FALSE(d.pending());
  feed(d, 2, 30.0, 1.0, false);  // a heel strike: 3 g, under the threshold
  feed(d, 1, 0.0, 0.0, true);
  EXPECT_EQ(d.shocks(), 0);
  EXPECT_EQ(feed(d, 100, 0.0, 0.0, true), 0);
}

TEST(ShockDetector, BoundsAreDroppedAfterMaxWaitAndOffAtZero) {
  ShockDetector d(49.0, 0.05, 0.5, kG, 1.0);
  feed(d, 2, 80.0, 4.0, false);
  EXPECT_EQ(feed(d, 120, 0.0, 0.1, false), 0);  // 1.2 s without quasi-static evidence
  EXPECT_FALSE(d.pending());
  EXPECT_EQ(feed(d, 100, 0.0, 0.1, true), 0);
  ShockDetector off(0.0);
  EXPECT_EQ(feed(off, 2, 500.0, 10.0, false) + feed(off, 100, 0.0, 0.0, true), 0);
  EXPECT_EQ(off.shocks(), 0);
}

}  // namespace
}  // namespace fusegraph
