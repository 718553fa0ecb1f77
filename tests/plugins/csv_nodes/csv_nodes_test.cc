// csv_source → csv_sink pipelines built from YAML: values, invalid cells, timestamps, secondary
// sources, decimation, atomic output after a failed run, and configuration errors with lines.
// The plugins are linked statically.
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

TEST_F(CsvNodes, CopiesScaledColumnsAndLeavesInvalidOutputsEmpty) {
  const auto in = file("in.csv",
                       "t,label,ax,ay,az,temp\n"
                       "0.00,a,0.1,0.2,9.81,25.5\n"
                       "0.01,b,0.3,,9.80,25.75\n"
                       "0.02,c,0.5,NaN,9.79,\n"
                       "0.03,d,0.7,0.8,inf,26\n"
                       "0.04,e,-1e-3,2.5e2,9.78,26.25\n");
  Graph g = build(source_head(in) + R"(      outputs:
        accel: {type: vector3, columns: [ax, ay, az]}
        temp:  {type: scalar, columns: [temp], scale: 2}
        az:    {type: scalar, columns: [az]}
)" + sink_of({"src.accel", "src.temp", "src.az"}));
  const RunSummary s = g.run();
  EXPECT_EQ(s.samples, 5);
  std::vector<std::string> header;
  const auto rows = output(&header);
  EXPECT_EQ(header, (std::vector<std::string>{"t", "accel.x", "accel.y", "accel.z", "temp", "az"}));
  ASSERT_EQ(rows.size(), 5u);
  const double nan = std::nan("");
  const std::vector<std::vector<double>> expected = {{0.00, 0.1, 0.2, 9.81, 51.0, 9.81},
                                                     {0.01, nan, nan, nan, 51.5, 9.80},
                                                     {0.02, nan, nan, nan, nan, 9.79},
                                                     {0.03, nan, nan, nan, 52.0, nan},
                                                     {0.04, -1e-3, 2.5e2, 9.78, 52.5, 9.78}};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    for (std::size_t j = 0; j < expected[i].size(); ++j) {
      if (std::isnan(expected[i][j])) {
        EXPECT_TRUE(std::isnan(rows[i][j])) << i << "," << j;
      } else {
        EXPECT_EQ(rows[i][j], expected[i][j]) << i << "," << j;  // exact: text round-trips
      }
    }
  }
  // Invalid inputs are empty cells, not zeros, in the file itself.
  EXPECT_NE(slurp(out_).find("\n0.01,,,,51.5,9.8\n"), std::string::npos) << slurp(out_);
  EXPECT_EQ(report_count(s, "src", "accel: invalid (missing cells)"), 3);
  EXPECT_EQ(report_count(s, "src", "temp: invalid (missing cells)"), 1);
  EXPECT_EQ(report_count(s, "src", "rows delivered"), 5);
  EXPECT_EQ(report_count(s, "out", "rows written"), 5);
  EXPECT_EQ(fs::directory_iterator(dir_ / "out")->path().filename(), "result.csv");
}

TEST_F(CsvNodes, ComponentNamesComeFromTheConnectedType) {
  const auto in = file("in.csv", "time_ms,r,p,y,qw,qx,qy,qz\n1000,0.1,0.2,0.3,1,0,0,0\n");
  Graph g = build(source_head(in) + R"(      time: time_ms
      time_scale: 0.001
      outputs:
        att: {type: euler, columns: [r, p, y]}
        q: {type: quaternion, columns: [qw, qx, qy, qz]}
        v: {type: vector<2>, columns: [p, y]}
)" + sink_of({"src.att", "src.q", "src.v"}));
  g.run();
  // A type with named components keeps its names; vector<n> takes the column names.
  EXPECT_EQ(
      slurp(out_),
      "t,att.roll,att.pitch,att.yaw,q.w,q.x,q.y,q.z,v.p,v.y\n1,0.1,0.2,0.3,1,0,0,0,0.2,0.3\n");
}

TEST_F(CsvNodes, SemicolonAndTabDelimiters) {
  for (const std::string d : {";", "\t"}) {
    const auto in = file("in.csv", "t" + d + "x\n0" + d + "1.5\n1" + d + "-2\n");
    Graph g = build(R"(nodes:
  src: {type: csv_source, params: {path: )" +
                    in + R"(, delimiter: ")" + (d == ";" ? ";" : "\\t") +
                    R"(", outputs: {x: {type: scalar, columns: [x]}}}}
)" + sink_of({"src.x"}));
    g.run();
    EXPECT_EQ(slurp(out_), "t,x\n0,1.5\n1,-2\n") << (d == ";" ? "semicolon" : "tab");
  }
}

TEST_F(CsvNodes, NonIncreasingTimestampsAreSkippedAndCounted) {
  // Issue 13 item 10: an infinite stamp was counted as "time missing"; it is its own line now.
  const auto in = file("in.csv", "t,x\n0,1\n1,2\n1,3\n0.5,4\n,5\ninf,7\n2,6\n");
  Graph g = build(R"(nodes:
  src: {type: csv_source, params: {path: )" +
                  in + R"(, max_skipped_share: 1, outputs: {x: {type: scalar, columns: [x]}}}}
)" + sink_of({"src.x"}));
  const RunSummary s = g.run();
  EXPECT_EQ(s.samples, 3);
  EXPECT_EQ(output(), (std::vector<std::vector<double>>{{0, 1}, {1, 2}, {2, 6}}));
  EXPECT_EQ(report_count(s, "src", "rows skipped: time not increasing"), 2);
  EXPECT_EQ(report_count(s, "src", "rows skipped: time missing"), 1);
  EXPECT_EQ(report_count(s, "src", "rows skipped: time infinite"), 1);
}

TEST_F(CsvNodes, RateStartStopEveryAndPrecision) {
  std::string text = "x\n";
  for (int k = 0; k < 100; ++k) text += std::to_string(k) + ".123456\n";
  const auto in = file("in.csv", text);
  Graph g = build(R"(nodes:
  src:
    type: csv_source
    params: {path: )" +
                  in + R"(, rate: 50, start: 0.1, stop: 0.5,
             outputs: {x: {type: scalar, columns: [x]}}}
)" + sink_of({"src.x"}, ", every: 3, precision: 4"));
  const RunSummary s = g.run();
  // Rows k = 5..25 have t = k/50 in [0.1, 0.5]; every third of them is written: k = 5, 8, ..., 23.
  EXPECT_EQ(s.samples, 21);
  const auto rows = output();
  ASSERT_EQ(rows.size(), 7u);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const int k = 5 + 3 * static_cast<int>(i);
    EXPECT_DOUBLE_EQ(rows[i][0], k / 50.0);
    char expect[32];
    std::snprintf(expect, sizeof expect, "%.4g", k + 0.123456);  // 4 significant digits
    EXPECT_EQ(rows[i][1], std::stod(expect)) << k;
  }
  EXPECT_EQ(report_count(s, "src", "rows before start"), 5);
}

TEST_F(CsvNodes, SecondarySourceDeliversRowsAtOrBeforeTheTick) {
  std::string clock = "t,a\n", slow = "t,b\n";
  for (int k = 0; k < 10; ++k) clock += std::to_string(k * 0.1) + "," + std::to_string(k) + "\n";
  // Rows at 0.05, 0.25 and 0.26 (both before the tick at 0.3: the older is dropped), 0.7.
  slow += "0.05,100\n0.25,101\n0.26,102\n0.7,103\n";
  const auto a = file("clock.csv", clock);
  const auto b = file("slow.csv", slow);
  Graph g = build(R"(nodes:
  fast: {type: csv_source, params: {path: )" +
                  a + R"(, outputs: {a: {type: scalar, columns: [a]}}}}
  slow: {type: csv_source, params: {path: )" +
                  b + R"(, outputs: {b: {type: scalar, columns: [b]}}}}
)" + sink_of({"fast.a", "slow.b"}));
  const RunSummary s = g.run();
  EXPECT_EQ(s.samples, 10);
  const auto rows = output();
  ASSERT_EQ(rows.size(), 10u);
  const double nan = std::nan("");
  const std::vector<double> b_expected = {nan, 100, nan, 102, nan, nan, nan, 103, nan, nan};
  for (int k = 0; k < 10; ++k) {
    EXPECT_EQ(rows[k][1], k);
    if (std::isnan(b_expected[k])) {
      EXPECT_TRUE(std::isnan(rows[k][2])) << k;
    } else {
      EXPECT_EQ(rows[k][2], b_expected[k]) << k;
    }
  }
  EXPECT_EQ(report_count(s, "slow", "rows dropped: several before one tick"), 1);
  EXPECT_EQ(report_count(s, "slow", "rows delivered"), 3);
}

TEST_F(CsvNodes, FailedRunLeavesNoOutputAndKeepsAnOldOne) {
  const auto in = file("in.csv", "t,x\n0,1\n1,2\n2,3\n3,x1\n4,5\n");
  fs::create_directories(dir_ / "out");
  std::ofstream(out_) << "previous result\n";
  std::optional<Graph> g = build(R"(nodes:
  src: {type: csv_source, params: {path: )" +
                                 in + R"(, outputs: {x: {type: scalar, columns: [x]}}}}
)" + sink_of({"src.x"}));
  try {
    g->run();
    FAIL() << "the malformed row did not stop the run";
  } catch (const CsvError& e) {
    EXPECT_EQ(std::string(e.what()), in + ":5: column 'x': not a number: \"x1\"");
  }
  EXPECT_EQ(slurp(out_), "previous result\n");
  g.reset();  // destroying the graph deletes the sink's temporary
  EXPECT_EQ(slurp(out_), "previous result\n");
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir_ / "out")) names.push_back(e.path().filename());
  EXPECT_EQ(names, std::vector<std::string>{"result.csv"});
}

TEST_F(CsvNodes, SkipBadRowsCountsThemAndRunsOn) {
  const auto in = file("in.csv", "t,x\n0,1\n1,2\n2,3,4\n3,x1\n4,5\n");
  Graph g = build(R"(nodes:
  src: {type: csv_source, params: {path: )" +
                  in +
                  R"(, skip_bad_rows: true, max_skipped_share: 0.4,
        outputs: {x: {type: scalar, columns: [x]}}}}
)" + sink_of({"src.x"}));
  const RunSummary s = g.run();
  EXPECT_EQ(output(), (std::vector<std::vector<double>>{{0, 1}, {1, 2}, {4, 5}}));
  EXPECT_EQ(report_count(s, "src", "malformed rows skipped"), 2);
}

// Issue 14 item 5: a run that skipped more than max_skipped_share (default 1 %) of its rows
// exited 0 (the calibration session lost 4 535 of 9 414 rows, unsorted). It fails with the count,
// the share and the first offending line of each kind, and leaves no output.
TEST_F(CsvNodes, TooManySkippedRowsFailTheRunNamingTheFirstLine) {
  std::string text = "t,x\n";
  for (int k = 0; k < 200; ++k) text += std::to_string(k) + ",1\n";
  text += "150,2\n150,3\n";  // lines 202 and 203: 2 of 202 rows, 0.99 %: accepted
  const auto ok = file("ok.csv", text);
  const auto bad = file("bad.csv", text + "120,4\n");  // 3 of 203, 1.5 %: too many
  const auto yaml = [&](const std::string& in) {
    return R"(nodes:
  src: {type: csv_source, params: {path: )" +
           in + R"(, outputs: {x: {type: scalar, columns: [x]}}}}
)" + sink_of({"src.x"});
  };
  Graph accepted = build(yaml(ok));
  EXPECT_EQ(report_count(accepted.run(), "src", "rows skipped: time not increasing"), 2);
  std::filesystem::remove(out_);
  Graph refused = build(yaml(bad));
  try {
    refused.run();
    FAIL() << "no error for 1.5 % of the rows skipped";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(bad + ": 3 rows skipped (1.5 % of 203 data rows, above "
                              "max_skipped_share 1 %): 3 with a time that does not increase, the "
                              "first at line 202"),
              std::string::npos)
        << what;
    EXPECT_NE(what.find("cannot sort"), std::string::npos) << what;
  }
  EXPECT_FALSE(std::filesystem::exists(out_));
}

TEST_F(CsvNodes, ConfigurationErrorsNameTheYamlLine) {
  const auto in = file("in.csv", "t,ax,ay\n0,1,2\n");
  const auto expect_error = [&](const std::string& outputs, int line, const std::string& fragment) {
    try {
      Graph g = build(source_head(in) + "      outputs:\n" + outputs + sink_of({"src.a"}));
      g.run();
      FAIL() << "no error; expected: " << fragment;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.where().line, line) << e.what();
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  // Line 7 is the first output entry.
  expect_error("        a: {type: vector3, columns: [ax, ay]}\n", 7,
               "type 'vector3' has 3 components but 2 columns are given");
  expect_error("        a: {type: vector9, columns: [ax]}\n", 7, "unknown port type 'vector9'");
  expect_error("        a:\n          type: vector<2>\n          columns: [ax, gz]\n", 9,
               "nodes.src.params.outputs.a.columns: column 'gz' is not in the header of " + in +
                   " (t, ax, ay)");
  expect_error("        a: {type: scalar, columns: [ax], scal: 2}\n", 7, "unknown parameter");
  expect_error("        a: {type: scalar, columns: [ax], scale: [1, 2]}\n", 7,
               "expected 1 number, got 2");
  EXPECT_FALSE(std::filesystem::exists(out_));

  // No time column and no rate: the error points at the params and says what to do.
  const auto no_time = file("no_time.csv", "ax\n1\n");
  try {
    Graph g = build(source_head(no_time) + "      outputs: {a: {type: scalar, columns: [ax]}}\n" +
                    sink_of({"src.a"}));
    g.run();
    FAIL() << "no error for a missing time column";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.where().line, 5) << e.what();
    EXPECT_NE(std::string(e.what()).find("column 't' is not in the header of " + no_time +
                                         " (ax); set 'time' to the time column, or 'rate'"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace fusegraph::csv_nodes_test
