// csv_source / csv_sink on gzip files and on a real BROAD log, checked against a second reader.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "csv_nodes_fixture.hpp"

namespace fusegraph::csv_nodes_test {
namespace {

// `path: "-"` reads standard input, once: a second start (a replay for an offline node, or a
// second run) is refused with the reason, not read as an empty file.
TEST_F(CsvNodes, StandardInputIsReadOnceAndASecondReadIsRefused) {
  const std::string in = file("in.csv", "t,x\n0,1\n1,2\n");
  const int saved = ::dup(STDIN_FILENO);
  const int fd = ::open(in.c_str(), O_RDONLY);
  ::dup2(fd, STDIN_FILENO);
  ::close(fd);
  Graph g = build(R"(nodes:
  src: {type: csv_source, params: {path: "-", outputs: {x: {type: scalar, columns: [x]}}}}
)" + sink_of({"src.x"}));
  g.run();
  std::string second;
  try {
    g.run();
  } catch (const ConfigError& e) {
    second = e.what();
  }
  ::dup2(saved, STDIN_FILENO);
  ::close(saved);
  EXPECT_EQ(output(), (std::vector<std::vector<double>>{{0, 1}, {1, 2}}));
  EXPECT_NE(second.find("standard input (-) can be read only once"), std::string::npos) << second;
}

TEST_F(CsvNodes, GzipInputWithProgressAndGzipOutput) {
  const std::string in = (dir_ / "in.csv.gz").string();
  {
    CsvWriter w(in, {"t", "v"});
    for (int k = 0; k < 50000; ++k) w.write_row(std::vector<double>{k * 0.01, k * 0.5});
    w.commit();
  }
  const std::string out = (dir_ / "out.csv.gz").string();
  Graph g = build(R"(nodes:
  src: {type: csv_source, params: {path: )" +
                  in + R"(, outputs: {v: {type: scalar, columns: [v]}}}}
  out: {type: csv_sink, params: {path: )" +
                  out + R"(, inputs: [v]}}
connections:
  - src.v -> out.v
)");
  std::vector<double> seen;
  const RunSummary s = g.run([&](double p) { seen.push_back(p); });
  EXPECT_EQ(s.samples, 50000);
  ASSERT_GE(seen.size(), 2u);
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
  EXPECT_EQ(seen.back(), 1.0);
  EXPECT_EQ(dynamic_cast<Source*>(g.node("src"))->progress(), 1.0);
  CsvReader r(out);
  EXPECT_TRUE(r.compressed());
  std::int64_t k = 0;
  while (r.next()) {
    ASSERT_EQ(r.value(0), k * 0.01);
    ASSERT_EQ(r.value(1), k * 0.5);
    ++k;
  }
  EXPECT_EQ(k, 50000);
}

TEST_F(CsvNodes, BroadTrialMatchesANaiveReader) {
  const std::string path =
      std::string(FUSEGRAPH_SHARED_DATA_DIR) + "/broad/02_undisturbed_slow_rotation_B.csv.gz";
  if (!fs::exists(path)) GTEST_SKIP() << "real data not found: " << path;

  std::int64_t rows = 0, q_missing = 0, moving = 0;
  double sum_ax = 0.0, sum_qw = 0.0;
  {
    gzFile gz = gzopen(path.c_str(), "rb");
    ASSERT_NE(gz, nullptr);
    char line[4096];
    ASSERT_NE(gzgets(gz, line, sizeof line), nullptr);  // header
    while (gzgets(gz, line, sizeof line) != nullptr) {
      std::vector<std::string> cells(1);
      for (const char* c = line; *c != '\0' && *c != '\n'; ++c) {
        if (*c == ',') {
          cells.emplace_back();
        } else {
          cells.back() += *c;
        }
      }
      ASSERT_EQ(cells.size(), 15u);
      ++rows;
      sum_ax += std::strtod(cells[4].c_str(), nullptr);
      if (cells[10].empty()) {
        ++q_missing;
      } else {
        sum_qw += std::strtod(cells[10].c_str(), nullptr);
      }
      moving += std::strtod(cells[14].c_str(), nullptr) == 1.0;
    }
    gzclose(gz);
  }
  ASSERT_EQ(rows, 53240);  // trials.json

  Graph g = build(source_head(path) + R"(      outputs:
        gyro: {type: vector3, columns: [gx, gy, gz]}
        accel: {type: vector3, columns: [ax, ay, az]}
        q: {type: quaternion, columns: [qw, qx, qy, qz]}
        movement: {type: flag, columns: [movement]}
)" + sink_of({"src.accel", "src.q", "src.movement"}));
  const RunSummary s = g.run();
  EXPECT_EQ(s.samples, rows);
  EXPECT_EQ(report_count(s, "src", "q: invalid (missing cells)"), q_missing);
  EXPECT_EQ(report_count(s, "src", "rows skipped: time not increasing"), -1);  // none
  double out_ax = 0.0, out_qw = 0.0;
  std::int64_t out_rows = 0, out_q_missing = 0, out_moving = 0;
  std::vector<std::string> header;
  for (const auto& r : output(&header)) {
    ++out_rows;
    out_ax += r[1];
    if (std::isnan(r[4])) {
      ++out_q_missing;
    } else {
      out_qw += r[4];
    }
    out_moving += r[8] == 1.0;
  }
  EXPECT_EQ(header[4], "q.w");
  EXPECT_EQ(header[8], "movement");
  EXPECT_EQ(out_rows, rows);
  EXPECT_EQ(out_q_missing, q_missing);
  EXPECT_EQ(out_moving, moving);
  EXPECT_EQ(out_ax, sum_ax);  // same numbers summed in the same order: bit-identical
  EXPECT_EQ(out_qw, sum_qw);
}

}  // namespace
}  // namespace fusegraph::csv_nodes_test
