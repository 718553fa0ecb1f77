// The attitude_filter and attitude_smoother nodes through a graph (csv_source → node → csv_sink):
//  - attitude_filter writes what AttitudeFilter computes (as the node drives it), one row per
//    input row, on every port; the Euler angles are those of the quaternion (ZYX, from its
//    rotation matrix);
//  - its innovation, S and NIS are those of the filter's last correction;
//  - attitude_smoother (an offline node: two passes, the source replayed) writes one row per
//    input row, equal to AttitudeSmoother run directly on the rows it buffered.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "attitude_filter.hpp"
#include "attitude_graph.hpp"
#include "attitude_sim.hpp"
#include "attitude_smoother.hpp"
#include "fusegraph/math/rotation.hpp"

namespace fusegraph::attitude_test {
namespace {

using attitude::AttitudeFilterParams;
using attitude::AttitudeSmoother;

class AttitudeNodes : public ::testing::Test {
 protected:
  test_support::TempDir tmp_{"fusegraph_attitude_nodes"};
};

// 25 s at 100 Hz: 3 s of rest, the walk; a few rows with a NaN gyro cell, a gyro spike, rows
// with the accelerometer missing.
std::vector<ImuSample> node_log() {
  const Motion motion(walk_config(25.0), 8, 3.0);
  ImuOptions o;
  o.duration = 25.0;
  o.bias = Eigen::Vector3d(0.004, -0.006, 0.003);
  o.seed = 8;
  std::vector<ImuSample> v = simulate(motion, o);
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (k % 331 == 100) v[k].gyro(1) = std::numeric_limits<double>::quiet_NaN();
    if (k % 157 == 80) v[k].has_accel = false;
  }
  v[1200].gyro(2) = 1e154;
  return v;
}

// ZYX roll, pitch, yaw of a rotation, from its matrix (R = Rz(yaw) Ry(pitch) Rx(roll)).
Eigen::Vector3d zyx_angles(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d r = q.normalized().toRotationMatrix();
  return Eigen::Vector3d(std::atan2(r(2, 1), r(2, 2)), std::asin(std::clamp(-r(2, 0), -1.0, 1.0)),
                         std::atan2(r(1, 0), r(0, 0)));
}

TEST_F(AttitudeNodes, FilterNodeWritesWhatTheFilterComputesOnEveryPort) {
  const std::vector<ImuSample> data = node_log();
  const CsvTable out =
      run_pipeline(tmp_,
                   pipeline_yaml(csv_source_yaml(), "attitude_filter", "",
                                 {"quaternion", "euler", "gyro_bias", "tilt_covariance", "rest"}),
                   write_log(tmp_, data));
  ASSERT_EQ(out.rows.size(), data.size());
  const int cq = out.column("quaternion"), ce = out.column("euler"), cb = out.column("gyro_bias"),
            cc = out.column("tilt_covariance"), cr = out.column("rest");
  ASSERT_GE(std::min({cq, ce, cb, cc, cr}), 0);
  NodeLikeDriver d;
  double worst = 0.0, worst_euler = 0.0;
  int rest_rows = 0;
  for (std::size_t k = 0; k < data.size(); ++k) {
    d.feed(data[k]);
    ASSERT_TRUE(d.filter.initialized());
    const auto& row = out.rows[k];
    ASSERT_EQ(row[0], data[k].t);
    const Eigen::Vector4d q = rotation::to_wxyz(d.filter.orientation_at_stamp());
    for (int i = 0; i < 4; ++i) worst = std::max(worst, std::abs(row[cq + i] - q(i)));
    for (int i = 0; i < 3; ++i) {
      worst = std::max(worst, std::abs(row[cb + i] - d.filter.gyro_bias()(i)));
    }
    const Eigen::Matrix2d c = d.filter.tilt_covariance();
    for (int i = 0; i < 4; ++i) {
      if (d.filter.acquired()) {
        worst = std::max(worst, std::abs(row[cc + i] - c(i / 2, i % 2)));
      } else {
        EXPECT_TRUE(std::isnan(row[cc + i])) << "no covariance before the first acquisition";
      }
    }
    worst = std::max(worst, std::abs(row[cr] - (d.filter.at_rest() ? 1.0 : 0.0)));
    rest_rows += row[cr] == 1.0;
    const Eigen::Vector3d e = zyx_angles(d.filter.orientation_at_stamp());
    for (int i = 0; i < 3; ++i) worst_euler = std::max(worst_euler, std::abs(row[ce + i] - e(i)));
  }
  std::printf(
      "filter node: %zu rows, %d at rest; worst |node − filter| %.2e, Euler angles vs ZYX "
      "of the quaternion %.2e rad\n",
      data.size(), rest_rows, worst, worst_euler);
  // Shortest exact text both ways: the node's doubles come back unchanged.
  EXPECT_EQ(worst, 0.0);
  EXPECT_LT(worst_euler, 1e-12);  // atan2 against asin for the pitch: rounding (measured ~1e-16)
  EXPECT_GT(rest_rows, 100);      // the 3 s of rest at the start, from 1.5 s on
}

// Runs the filter node with its innovation, S and NIS written; for each row, whether the driven
// filter applied v̂ = 0 there (corrected()), or used no sample.
struct InnovationRows {
  CsvTable out;
  int cn = -1, ci = -1, cs = -1;
  std::vector<char> correction, unused;
  NodeLikeDriver driver;
  std::vector<double> nis;
  std::vector<Eigen::Vector2d> innovation;
  std::vector<Eigen::Matrix2d> s;
};

InnovationRows innovation_rows(const test_support::TempDir& tmp) {
  const std::vector<ImuSample> data = node_log();
  InnovationRows r;
  r.out = run_pipeline(
      tmp, pipeline_yaml(csv_source_yaml(), "attitude_filter", "", {"nis", "innovation", "S"}),
      write_log(tmp, data));
  r.cn = r.out.column("nis");
  r.ci = r.out.column("innovation");
  r.cs = r.out.column("S");
  for (const ImuSample& sample : data) {
    const bool fed = r.driver.feed(sample);
    const attitude::SampleUse use = r.driver.last_use;
    r.correction.push_back(fed && r.driver.filter.corrected());
    r.unused.push_back(!fed || use == attitude::SampleUse::kRejected);
    r.nis.push_back(r.driver.filter.nis());
    r.innovation.push_back(r.driver.filter.innovation());
    r.s.push_back(r.driver.filter.innovation_covariance());
  }
  return r;
}

TEST_F(AttitudeNodes, FilterNodeInnovationIsTheLastCorrections) {
  // At a correction the row carries its innovation (v̂ before the update), S and NIS exactly; a
  // row whose sample the node or the filter could not use has none.
  const InnovationRows r = innovation_rows(tmp_);
  ASSERT_EQ(r.out.rows.size(), r.correction.size());
  ASSERT_GE(std::min({r.cn, r.ci, r.cs}), 0);
  int corrections = 0, unused = 0;
  double worst = 0.0, nis_sum = 0.0;
  for (std::size_t k = 0; k < r.out.rows.size(); ++k) {
    const auto& row = r.out.rows[k];
    if (r.unused[k]) {
      ++unused;
      EXPECT_TRUE(std::isnan(row[r.cn]) && std::isnan(row[r.ci]) && std::isnan(row[r.cs])) << k;
    }
    if (!r.correction[k]) continue;
    ++corrections;
    nis_sum += r.nis[k];
    ASSERT_FALSE(std::isnan(row[r.cn])) << k;
    worst = std::max(worst, std::abs(row[r.cn] - r.nis[k]));
    for (int i = 0; i < 2; ++i)
      worst = std::max(worst, std::abs(row[r.ci + i] - r.innovation[k](i)));
    for (int i = 0; i < 4; ++i)
      worst = std::max(worst, std::abs(row[r.cs + i] - r.s[k](i / 2, i % 2)));
  }
  std::printf(
      "%d corrections with an accelerometer sample in %zu rows (mean NIS %.2f), %d rows "
      "without a usable sample; worst |node − filter| %.2e\n",
      corrections, r.out.rows.size(), nis_sum / std::max(1, corrections), unused, worst);
  EXPECT_GT(corrections, static_cast<int>(r.out.rows.size()) / 3);  // every 2nd-3rd row, from 1.5 s
  EXPECT_LT(corrections, static_cast<int>(r.out.rows.size()) / 2 + 1);
  EXPECT_EQ(unused, 9);   // the 8 NaN gyro rows and the spike
  EXPECT_EQ(worst, 0.0);  // shortest exact text both ways
}

// The innovation, S and NIS exist once per correction interval (20 ms: every second or third
// sample at 100 Hz), "valid when corrected()" (attitude_filter.hpp), not on the rows in between
// nor during an acquisition: a NIS average over the output would count each correction two or
// three times and every acquisition sample with the last value (0 at the start). (Until befa03c
// the node published them on every row with an accelerometer sample: 1542 of these 2500 rows.)
TEST_F(AttitudeNodes, FilterNodeInnovationIsValidOnlyAtTheCorrections) {
  const InnovationRows r = innovation_rows(tmp_);
  ASSERT_EQ(r.out.rows.size(), r.correction.size());
  int valid = 0, mismatched = 0;
  for (std::size_t k = 0; k < r.out.rows.size(); ++k) {
    const bool is_valid = !std::isnan(r.out.rows[k][r.cn]);
    valid += is_valid;
    mismatched += is_valid != static_cast<bool>(r.correction[k]);
  }
  std::printf("innovation valid on %d rows, %d of them or of the corrections mismatched\n", valid,
              mismatched);
  EXPECT_EQ(mismatched, 0);
}

TEST_F(AttitudeNodes, SmootherNodeWritesOneRowPerInputRowEqualToTheSmoother) {
  const std::vector<ImuSample> data = node_log();
  const std::string yaml = pipeline_yaml(csv_source_yaml(), "attitude_smoother", "",
                                         {"quaternion", "euler", "gyro_bias", "gravity"});
  const std::string out_path = tmp_.path("out.csv");
  Graph g = test_support::build_graph(
      replace_all(replace_all(yaml, "LOG", write_log(tmp_, data)), "OUT", out_path),
      tmp_.root().string());
  ASSERT_EQ(g.node("att")->passes(), 2);
  const RunSummary summary = g.run();
  const CsvTable out = read_table(out_path);
  ASSERT_EQ(out.rows.size(), data.size());

  // The smoother directly, on the rows the node buffers: gyro finite and within gyro_max.
  const AttitudeFilterParams p;
  AttitudeSmoother smoother(p);
  std::vector<int> row_sample;
  int skipped = 0;
  for (const ImuSample& d : data) {
    if (!d.gyro.allFinite() || d.gyro.cwiseAbs().maxCoeff() > p.gyro_max) {
      row_sample.push_back(-1);
      ++skipped;
      continue;
    }
    AttitudeSmoother::Sample s;
    s.t = d.t;
    s.gyro = d.gyro;
    s.accel = d.accel;
    s.has_accel = d.has_accel;
    row_sample.push_back(static_cast<int>(smoother.size()));
    smoother.add(s);
  }
  smoother.smooth();
  EXPECT_EQ(skipped, 9);  // 8 NaN gyro rows and the spike
  EXPECT_EQ(test_support::report_count(summary, "att", "gyro missing or non-finite") +
                test_support::report_count(summary, "att", "gyro beyond gyro_max"),
            skipped);
  EXPECT_EQ(test_support::report_count(summary, "att", "samples smoothed"),
            static_cast<std::int64_t>(smoother.size()));
  const int cq = out.column("quaternion"), cb = out.column("gyro_bias"), cg = out.column("gravity"),
            ce = out.column("euler");
  ASSERT_GE(std::min({cq, cb, cg, ce}), 0);
  double worst = 0.0, worst_truth = 0.0, worst_euler = 0.0;
  int k = -1;
  for (std::size_t i = 0; i < data.size(); ++i) {
    if (row_sample[i] >= 0) k = row_sample[i];  // a skipped row holds the previous estimate
    ASSERT_GE(k, 0);
    const AttitudeSmoother::Estimate& e = smoother.estimate(static_cast<std::size_t>(k));
    ASSERT_TRUE(e.valid);
    const Eigen::Vector4d q = rotation::to_wxyz(e.orientation);
    for (int j = 0; j < 4; ++j) worst = std::max(worst, std::abs(out.rows[i][cq + j] - q(j)));
    for (int j = 0; j < 3; ++j) {
      worst = std::max(worst, std::abs(out.rows[i][cb + j] - e.gyro_bias(j)));
      worst = std::max(worst, std::abs(out.rows[i][cg + j] - e.lowpassed(j)));
    }
    const Eigen::Vector3d euler = zyx_angles(e.orientation);
    for (int j = 0; j < 3; ++j) {
      worst_euler = std::max(worst_euler, std::abs(out.rows[i][ce + j] - euler(j)));
    }
    ASSERT_EQ(out.rows[i][0], data[i].t);
    worst_truth = std::max(worst_truth, inclination_error(e.orientation, data[i].truth));
  }
  std::printf(
      "smoother node: %zu rows, %d skipped; worst |node − direct| %.2e, Euler angles vs ZYX "
      "of the quaternion %.2e rad; worst inclination error %.3f°\n",
      data.size(), skipped, worst, worst_euler, worst_truth / kDeg);
  EXPECT_EQ(worst, 0.0);
  EXPECT_LT(worst_euler, 1e-12);
  EXPECT_LT(worst_truth, 3.0 * kDeg);
}

}  // namespace
}  // namespace fusegraph::attitude_test
