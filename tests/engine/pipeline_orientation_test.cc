// The recommended orientation pipeline (configs/orientation.yaml's nodes) embedded through
// fusegraph::Pipeline: it gives the numbers of the same graph driven by csv_source and written
// by csv_sink (the independent path: file parsing, the clock's row handling, shortest-text
// formatting), including missing cells and a repeated stamp; and its steps allocate nothing,
// counted by the replaced global operator new (counting_new.cc).
#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "counting_new.hpp"
#include "fusegraph/pipeline.hpp"
#include "fusegraph_test_support.hpp"

namespace fusegraph {
namespace {

using test_support::static_graph_options;

const char* kEmbedNodes = R"(  monitor: {type: gravity_monitor}
  attitude: {type: attitude_filter}
)";
std::string embed_connections() {
  return "connections:\n" +
         test_support::connection_lines({"imu.accel -> monitor.accel", "imu.gyro -> monitor.gyro",
                                         "imu.gyro -> attitude.gyro", "imu.accel -> attitude.accel",
                                         "monitor.qri -> attitude.qri"});
}

std::string embed_yaml() {
  return std::string(
             "nodes:\n  imu: {type: input, params: {outputs: "
             "{gyro: {type: vector3}, accel: {type: vector3}}}}\n") +
         kEmbedNodes + embed_connections();
}

struct Sample {
  double t;
  double v[6];  // gx gy gz ax ay az; NaN = an empty cell
};

// A swaying, turning body at 200 Hz with rests, a few empty cells and one repeated stamp.
std::vector<Sample> samples() {
  std::vector<Sample> s;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int k = 0; k < 3000; ++k) {
    const double t = 0.005 * k;
    const double moving = (k / 600) % 2 == 1 ? 1.0 : 0.0;
    Sample x{t,
             {moving * 0.8 * std::sin(1.7 * t), moving * 0.5 * std::cos(1.1 * t), 0.3 * moving,
              0.4 * moving * std::sin(3.0 * t) + 0.01 * std::sin(40.0 * t), 0.3 * moving,
              9.81 + 0.02 * std::cos(37.0 * t)}};
    if (k == 700 || k == 701) x.v[0] = nan;  // gyro missing
    if (k == 1500) x.v[5] = nan;             // accel missing
    s.push_back(x);
    if (k == 2000) s.push_back({t, {0, 0, 0, 0, 0, 9.81}});  // repeated stamp: skipped
  }
  return s;
}

std::string number(double v) {
  if (std::isnan(v)) return "";
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// Rows of a CSV as numbers (NaN for an empty cell), header dropped.
std::vector<std::vector<double>> read_csv(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) {
      row.push_back(cell.empty() ? std::numeric_limits<double>::quiet_NaN() : std::stod(cell));
    }
    if (!line.empty() && line.back() == ',')
      row.push_back(std::numeric_limits<double>::quiet_NaN());
    rows.push_back(row);
  }
  return rows;
}

TEST(PipelineOrientation, EqualsTheGraphDrivenByCsvSource) {
  test_support::TempDir dir("fusegraph_embed");
  const std::vector<Sample> data = samples();
  {
    std::ofstream csv(dir.path("in.csv"));
    csv << "t,gx,gy,gz,ax,ay,az\n";
    for (const Sample& s : data) {
      csv << number(s.t);
      for (double v : s.v) csv << "," << number(v);
      csv << "\n";
    }
  }
  const std::string file_yaml =
      "nodes:\n" + test_support::imu_csv_source_yaml("in.csv") + kEmbedNodes +
      "  out: {type: csv_sink, params: {path: out.csv, inputs: [quaternion, gyro_bias]}}\n" +
      embed_connections() +
      test_support::connection_lines(
          {"attitude.quaternion -> out.quaternion", "attitude.gyro_bias -> out.gyro_bias"});
  Graph g = Graph::from_yaml(file_yaml, "file.yaml", dir.root().string(), static_graph_options());
  g.run();
  const auto expected = read_csv(dir.path("out.csv"));
  ASSERT_EQ(expected.size(), data.size() - 1);  // the repeated stamp is dropped

  Pipeline p = Pipeline::from_yaml(embed_yaml(), "embed.yaml", ".", static_graph_options());
  Pipeline::Input gyro = p.input("imu.gyro");
  Pipeline::Input accel = p.input("imu.accel");
  Pipeline::Output q = p.output("attitude.quaternion");
  Pipeline::Output bias = p.output("attitude.gyro_bias");
  std::size_t row = 0;
  int invalid_rows = 0;
  for (const Sample& s : data) {
    // One missing gyro row is withdrawn explicitly, the other staged with its NaN.
    if (std::isnan(s.v[0]) && s.t < 3.502) {
      gyro.set_invalid();
    } else {
      gyro.set(Eigen::Vector3d(s.v[0], s.v[1], s.v[2]), s.t);
    }
    accel.set(Eigen::Vector3d(s.v[3], s.v[4], s.v[5]), s.t);
    if (!p.step(s.t)) continue;
    ASSERT_LT(row, expected.size());
    const auto& e = expected[row++];
    ASSERT_EQ(e.size(), 8u);
    EXPECT_EQ(e[0], s.t);
    if (std::isnan(e[1])) {
      EXPECT_FALSE(q.valid()) << "row " << row;
      ++invalid_rows;
      continue;
    }
    ASSERT_TRUE(q.valid()) << "row " << row;
    for (int i = 0; i < 4; ++i) EXPECT_EQ(q[i], e[1 + i]) << "row " << row << " q" << i;
    for (int i = 0; i < 3; ++i) EXPECT_EQ(bias[i], e[5 + i]) << "row " << row << " b" << i;
  }
  EXPECT_EQ(row, expected.size());
  EXPECT_LT(invalid_rows, 10);  // a few rows at most: the comparison is of real estimates
  EXPECT_EQ(test_support::report_count(p.summary(), "imu", "steps skipped"), 1);
}

TEST(PipelineOrientation, StepsAllocateNothing) {
  Pipeline p = Pipeline::from_yaml(embed_yaml(), "embed.yaml", ".", static_graph_options());
  Pipeline::Input gyro = p.input("imu.gyro");
  Pipeline::Input accel = p.input("imu.accel");
  Pipeline::Output q = p.output("attitude.quaternion");
  p.start();
  const std::vector<Sample> data = samples();
  double checksum = 0.0;
  const long before = test_support::allocation_count();
  for (int pass = 0; pass < 2; ++pass) {
    const double offset = pass * 20.0;
    for (const Sample& s : data) {
      gyro.set(Eigen::Vector3d(s.v[0], s.v[1], s.v[2]), s.t + offset);
      accel.set(Eigen::Vector3d(s.v[3], s.v[4], s.v[5]), s.t + offset);
      p.step(s.t + offset);
      if (q.valid()) checksum += q[0];
    }
  }
  const long during = test_support::allocation_count() - before;
  EXPECT_EQ(during, 0) << "allocations in " << 2 * data.size() << " steps";
  EXPECT_GT(checksum, 0.0);
  // The counter counts: building a pipeline allocates.
  const long at_build = test_support::allocation_count();
  Pipeline other = Pipeline::from_yaml(embed_yaml(), "embed.yaml", ".", static_graph_options());
  EXPECT_GT(test_support::allocation_count(), at_build);
}

}  // namespace
}  // namespace fusegraph
