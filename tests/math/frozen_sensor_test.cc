// FrozenSensor (fusegraph/math/frozen_sensor.hpp): bit-identical readings for stuck_s, counted
// in sample periods, are frozen from the repeat that covers stuck_s to the first fresh reading.
#include "fusegraph/math/frozen_sensor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace fusegraph {
namespace {

const Eigen::Vector3d kGyro(0.01, -0.02, 0.003), kAccel(0.1, 0.2, 9.8);

TEST(FrozenSensor, FrozenFromTheRepeatThatCoversStuckSUntilAFreshReading) {
  for (const double period : {0.01, 0.0035, 0.001}) {  // 100 Hz, BROAD's 286 Hz, 1 kHz
    FrozenSensor f(0.1);
    const int repeats = static_cast<int>(std::lround(0.1 / period));
    EXPECT_FALSE(f.update(kGyro, kAccel, period));  // the first reading: nothing repeated
    for (int k = 1; k < repeats; ++k) {
      ASSERT_FALSE(f.update(kGyro, kAccel, period)) << period << " repeat " << k;
    }
    EXPECT_TRUE(f.update(kGyro, kAccel, period)) << period;  // n repeats cover n·T = 0.1 s
    EXPECT_TRUE(f.update(kGyro, kAccel, period));
    EXPECT_EQ(f.runs(), 1);
    EXPECT_EQ(f.samples(), 2);
    EXPECT_FALSE(f.ended());
    // One channel changes in its last bit: fresh, and the run has ended.
    const Eigen::Vector3d fresh(std::nextafter(kGyro.x(), 1.0), kGyro.y(), kGyro.z());
    EXPECT_FALSE(f.update(fresh, kAccel, period));
    EXPECT_TRUE(f.ended());
    EXPECT_EQ(f.repeat_time(), 0.0);
    EXPECT_FALSE(f.update(fresh, kAccel + Eigen::Vector3d(0, 0, 1e-6), period));
    EXPECT_FALSE(f.ended());
  }
}

TEST(FrozenSensor, NoisyReadingsNaNAndOffNeverFreeze) {
  FrozenSensor f(0.1);
  for (int k = 0; k < 1000; ++k) {  // one channel differing each sample, the rest frozen
    const Eigen::Vector3d a = kAccel + Eigen::Vector3d(0, 0, 1e-4 * (k % 2));
    ASSERT_FALSE(f.update(kGyro, a, 0.01));
  }
  const Eigen::Vector3d nan = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  for (int k = 0; k < 100; ++k) ASSERT_FALSE(f.update(nan, kAccel, 0.01));  // NaN ≠ NaN
  FrozenSensor off(0.0);
  for (int k = 0; k < 100; ++k) ASSERT_FALSE(off.update(kGyro, kAccel, 0.01));
  EXPECT_EQ(f.runs() + off.runs(), 0);
}

}  // namespace
}  // namespace fusegraph
