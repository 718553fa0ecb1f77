// Bad samples on the simulated walk (attitude_robustness.hpp): NaN bursts, a saturated
// accelerometer during heel strikes, a gyro spike of 1e154 rad/s.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "attitude_robustness.hpp"

namespace fusegraph::attitude_test {
namespace {

// 0.5 s with gyro and accel NaN at 15 s; 0.5 s with only the accelerometer NaN at 45 s.
struct NanCase {
  std::vector<ImuSample> clean, data;
  int both = 0, accel_only = 0;
};
NanCase nan_bursts() {
  NanCase c;
  c.clean = c.data = walk(70.0, false);
  for (ImuSample& s : c.data) {
    if (s.t >= 15.0 && s.t < 15.5) {
      s.gyro = s.accel = Eigen::Vector3d::Constant(kNaN);
      ++c.both;
    }
    if (s.t >= 45.0 && s.t < 45.5) {
      s.accel = Eigen::Vector3d(kNaN, 0.0, kNaN);
      ++c.accel_only;
    }
  }
  return c;
}

TEST_F(AttitudeRobustness, NanBursts) {
  const NanCase c = nan_bursts();
  ASSERT_GE(c.both, 49);
  const DirectRun clean = run_direct(c.clean);
  const DirectRun d = run_direct(c.data);
  const ErrorTrace dev = deviation(d.error, d.q, clean);
  const Recovery rec_both = report("NaN gyro+accel 0.5 s, direct", dev, d.error, 15.0, 15.5);
  const Recovery rec_accel = report("NaN accel 0.5 s, direct", dev, d.error, 45.0, 45.5);
  expect_healthy(d);
  EXPECT_EQ(d.rejected, c.both);          // the gyro NaN samples
  EXPECT_EQ(d.propagated, c.accel_only);  // the accel NaN samples: the gyro alone
  expect_recovered(rec_accel, "NaN accel, direct");
  // Without the gyro for 0.5 s (above max_gap_s 0.25) the tilt is re-acquired: the mean force
  // in the gyro frame over acquire_s, then the filter from its steady state with the velocity
  // unknown: measured 9.1° off the clean run right after the hole (the rotation over it is
  // lost), under 1° of it 0.93 s later. (With max_gap_s 1 the hole was bridged by
  // interpolation, which took 10-15 s to get back under 1°.)
  expect_recovered(rec_both, "NaN gyro and accel, direct");

  const GraphRun g = run_graph(tmp_, csv_source_yaml(), write_log(tmp_, c.data), c.data);
  const ErrorTrace gdev = deviation(g.error, g.q, clean);
  const Recovery grec_both = report("NaN gyro+accel 0.5 s, graph", gdev, g.error, 15.0, 15.5);
  const Recovery grec_accel = report("NaN accel 0.5 s, graph", gdev, g.error, 45.0, 45.5);
  EXPECT_EQ(g.rows, c.data.size());
  EXPECT_TRUE(g.all_finite);
  EXPECT_GT(g.worst_tilt_eigenvalue, -1e-12);
  EXPECT_EQ(test_support::report_count(g.summary, "att", "gyro missing or non-finite"), c.both);
  // (a row without gyro is skipped before its accelerometer is looked at)
  EXPECT_EQ(test_support::report_count(g.summary, "att", "accel missing or non-finite"),
            c.accel_only);
  EXPECT_EQ(test_support::report_count(g.summary, "att", "tilt (re-)acquisitions"), 2);
  EXPECT_EQ(test_support::report_count(g.summary, "att", "long stamp gaps"), 1);
  expect_recovered(grec_accel, "NaN accel, graph");
  expect_recovered(grec_both, "NaN gyro and accel, graph");
}

TEST_F(AttitudeRobustness, SaturatedAccelerometerDuringHeelStrikes) {
  const std::vector<ImuSample> data = walk(40.0, true);
  const double range = 2.0 * 9.81;
  int clipped = 0;
  std::vector<ImuSample> saturated = data;
  for (ImuSample& s : saturated) {
    const Eigen::Vector3d a = s.accel.cwiseMax(-range).cwiseMin(range);
    clipped += a != s.accel;
    s.accel = a;
  }
  const DirectRun clean = run_direct(data);
  const DirectRun d = run_direct(saturated);
  const ErrorTrace dev = deviation(d.error, d.q, clean);
  std::printf(
      "%d samples clipped at ±2 g; inclination RMSE from 10 s: %.3f° unclipped, %.3f° "
      "clipped; max deviation between the two %.3f°\n",
      clipped, clean.error.rms(10.0) / kDeg, d.error.rms(10.0) / kDeg, dev.max(0.0) / kDeg);
  EXPECT_GT(clipped, 20);  // the strongest strikes (10-30 m/s² pulses of 20 ms)
  expect_healthy(d);
  // Strikes all through the walk: the clipped run must stay within 1° of the unclipped one
  // (measured 0.1°: the clipped impulse is short and mostly vertical, so it hardly moves the
  // horizontal pseudo-velocity), and its RMSE within 10 % of it.
  EXPECT_LT(dev.max(0.0), 1.0 * kDeg);
  EXPECT_LT(d.error.rms(10.0), 1.1 * clean.error.rms(10.0));

  // accel_max just below the sensor's range: the samples at the rail are not corrected with
  // (propagated only). (A reading *equal* to accel_max counts as in range: "a larger |a_i|".)
  AttitudeFilterParams ranged;
  ranged.accel_max = 0.999 * range;
  const DirectRun r = run_direct(saturated, {}, ranged);
  const ErrorTrace rdev = deviation(r.error, r.q, clean);
  std::printf(
      "accel_max = 0.999 · 2 g: %d samples propagated only; RMSE %.3f°, max deviation "
      "%.3f°\n",
      r.propagated, r.error.rms(10.0) / kDeg, rdev.max(0.0) / kDeg);
  expect_healthy(r);
  EXPECT_EQ(r.propagated, clipped);
  EXPECT_LT(rdev.max(0.0), 1.0 * kDeg);

  const GraphRun g = run_graph(tmp_, csv_source_yaml(), write_log(tmp_, saturated), saturated);
  EXPECT_EQ(g.rows, saturated.size());
  EXPECT_TRUE(g.all_finite);
  EXPECT_GT(g.worst_tilt_eigenvalue, -1e-12);
  EXPECT_LT(deviation(g.error, g.q, clean).max(0.0), 1.0 * kDeg);
}

TEST_F(AttitudeRobustness, GyroSpike) {
  const std::vector<ImuSample> clean_data = walk(40.0, false);
  std::vector<ImuSample> data = clean_data;
  // One sample of 1e154 rad/s on every axis at 15 s (its square is still finite, a sum of three
  // is not far from overflow), and a single-axis one at 25 s.
  std::size_t k15 = 0, k25 = 0;
  for (std::size_t k = 0; k < data.size(); ++k) {
    if (k15 == 0 && data[k].t >= 15.0) k15 = k;
    if (k25 == 0 && data[k].t >= 25.0) k25 = k;
  }
  data[k15].gyro = Eigen::Vector3d::Constant(1e154);
  data[k25].gyro = Eigen::Vector3d(0.0, -1e154, 0.0);
  const DirectRun clean = run_direct(clean_data);
  const DirectRun d = run_direct(data);
  const ErrorTrace dev = deviation(d.error, d.q, clean);
  const Recovery rec = report("gyro spike, direct", dev, d.error, 15.0, 15.01);
  expect_healthy(d);
  EXPECT_EQ(d.rejected, 2);
  expect_recovered(rec, "gyro spike, direct");
  // One sample bridged by interpolation: the only visible effect is the estimate the node holds
  // at the rejected sample, one sample of rotation behind (≤ 0.4 rad/s × 10 ms = 0.23°;
  // measured 0.19°).
  EXPECT_LT(dev.max(0.0), 0.3 * kDeg);

  const GraphRun g = run_graph(tmp_, csv_source_yaml(), write_log(tmp_, data), data);
  EXPECT_EQ(g.rows, data.size());
  EXPECT_TRUE(g.all_finite);
  EXPECT_GT(g.worst_tilt_eigenvalue, -1e-12);
  EXPECT_EQ(test_support::report_count(g.summary, "att", "rejected"), 2);
  EXPECT_LT(deviation(g.error, g.q, clean).max(0.0), 0.3 * kDeg);
}

// Issue 13 item 3: one in-range sample of +20 rad/s on every axis (a 0.2 rad rotation per axis
// at 100 Hz that the motion did not make). Its neighbours agree, it is 20 rad/s from their mean:
// gyro_spike replaces its rotation by theirs when the next sample arrives. Without it the
// correction takes the filter's 4 s time constant and flows partly into the bias (measured on
// the fault table: 5.8° still 5–10 s after).
TEST_F(AttitudeRobustness, InRangeGyroSpikeIsReplaced) {
  const std::vector<ImuSample> clean_data = walk(30.0, false);
  std::vector<ImuSample> data = clean_data;
  std::size_t k15 = 0;
  while (data[k15].t < 15.0) ++k15;
  data[k15].gyro += Eigen::Vector3d::Constant(20.0);
  const DirectRun clean = run_direct(clean_data);
  const DirectRun d = run_direct(data);
  const ErrorTrace dev = deviation(d.error, d.q, clean);
  const Recovery rec = report("in-range gyro spike, direct", dev, d.error, 15.0, 15.01);
  expect_healthy(d);
  expect_recovered(rec, "in-range gyro spike, direct");
  // From the sample after the spike on, the estimate is the clean run's but for the velocity
  // the spike's rotated specific force added (a few mm/s).
  EXPECT_LT(dev.max(15.02), 0.2 * kDeg);
  AttitudeFilterParams off;
  off.gyro_spike = 0.0;
  const DirectRun d_off = run_direct(data, {}, off);
  EXPECT_GT(deviation(d_off.error, d_off.q, clean).max(15.02), 2.0 * kDeg);  // what it fixes
}

// Issue 13 item 3: every reading frozen for 1 s (a stalled sensor repeats its last registers).
// It reads as rest with a biased gyro; after stuck_time of identical readings they are rejected,
// so the first fresh reading spans the frozen time (beyond max_gap: the tilt is re-acquired).
TEST_F(AttitudeRobustness, FrozenSensorIsRejectedAndReacquired) {
  const std::vector<ImuSample> clean_data = walk(30.0, false);
  std::vector<ImuSample> data = clean_data;
  std::size_t k15 = 0;
  while (data[k15].t < 15.0) ++k15;
  int frozen = 0;
  for (std::size_t k = k15 + 1; k < data.size() && data[k].t < 16.0; ++k, ++frozen) {
    data[k].gyro = data[k15].gyro;
    data[k].accel = data[k15].accel;
  }
  const DirectRun clean = run_direct(clean_data);
  const DirectRun d = run_direct(data);
  const Recovery rec =
      report("frozen sensor 1 s, direct", deviation(d.error, d.q, clean), d.error, 15.0, 16.0);
  expect_healthy(d);
  expect_recovered(rec, "frozen sensor, direct");
  // All but the first stuck_time of the frozen samples are rejected.
  const double dt = data[1].t - data[0].t;
  EXPECT_NEAR(d.rejected, frozen - AttitudeFilterParams{}.stuck_time / dt, 2.0);
}

}  // namespace
}  // namespace fusegraph::attitude_test
