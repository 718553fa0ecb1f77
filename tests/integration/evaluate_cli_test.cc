// `fusegraph evaluate` end to end through the built CLI: a pipeline per recording, the printed
// table and the report file (the scoring itself: tests/evaluate/eval_trial_test.cc).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "fusegraph/io/csv.hpp"
#include "fusegraph_test_support.hpp"

namespace fusegraph::eval {
namespace {

namespace fs = std::filesystem;
using test_support::TempDir;

const std::string kBroad = std::string(FUSEGRAPH_SHARED_DATA_DIR) + "/broad";
const std::string kTrial = kBroad + "/02_undisturbed_slow_rotation_B.csv.gz";

TEST(EvaluateCli, RunsAPipelinePerRecordingAndPrintsTheTable) {
  const std::string bin = std::string(FUSEGRAPH_BINARY_DIR) + "/bin/fusegraph";
  if (!fs::exists(kTrial)) GTEST_SKIP() << "BROAD data not found at " << kBroad;
  TempDir dir("fusegraph_eval");
  // A pass-through pipeline: the "estimate" is the recording's own truth quaternion, so every
  // error must be exactly 0; this checks the wiring (source and sink paths, pairing, report).
  const std::string config = dir.path("passthrough.yaml");
  std::ofstream(config) << "nodes:\n"
                           "  imu: {type: csv_source, params: {path: x.csv, outputs: {q: {type: "
                           "quaternion, columns: [qw, qx, qy, qz]}}}}\n"
                           "  out: {type: csv_sink, params: {path: y.csv, inputs: [q]}}\n"
                           "connections:\n  - imu.q -> out.q\n";
  const std::string report = dir.path("report.csv");
  const std::string cmd = bin + " evaluate " + config + " --data " + kTrial + " --out " +
                          dir.path("out") + " --report " + report + " > " + dir.path("stdout");
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(dir.path("stdout"));
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("| 02_undisturbed_slow_rotation_B |"), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("| all_trials | 1 | 0.000 |"), std::string::npos) << text.str();
  EXPECT_TRUE(fs::exists(dir.path("out/passthrough__02_undisturbed_slow_rotation_B.csv")));
  CsvReader rep(report);
  rep.select({rep.column("incl RMSE"), rep.column("samples")});
  ASSERT_TRUE(rep.next());
  EXPECT_LT(rep.value(0), 1e-9);  // degrees
  EXPECT_GT(rep.value(1), 10000);
}

TEST(EvaluateCli, ScoresSimulatorLabelsThroughAPipeline) {
  const std::string bin = std::string(FUSEGRAPH_BINARY_DIR) + "/bin/fusegraph";
  TempDir dir("fusegraph_eval");
  // The simulator's truth file as the recording (it has qw..qz, so it is its own truth), piped
  // through csv_source → csv_sink: the quaternion and the label come back unchanged, so the
  // scores must be perfect — this checks the quasi_static pairing and the QRI columns end to end.
  const std::string sim_cmd = bin + " simulate " + std::string(FUSEGRAPH_SOURCE_DIR) +
                              "/configs/scenarios/fast_walk_impacts.yaml --out " + dir.path("sim") +
                              " > /dev/null";
  ASSERT_EQ(std::system(sim_cmd.c_str()), 0) << sim_cmd;
  const std::string config = dir.path("labels.yaml");
  std::ofstream(config) << "nodes:\n"
                           "  src: {type: csv_source, params: {path: x.csv, outputs: {\n"
                           "    q: {type: quaternion, columns: [qw, qx, qy, qz]},\n"
                           "    qri: {type: flag, columns: [quasi_static]}}}}\n"
                           "  sink: {type: csv_sink, params: {path: y.csv, inputs: [q, qri]}}\n"
                           "connections:\n  - src.q -> sink.q\n  - src.qri -> sink.qri\n";
  const std::string report = dir.path("report.csv");
  const std::string cmd = bin + " evaluate " + config + " --data " +
                          dir.path("sim/fast_walk_impacts_truth.csv") + " --out " +
                          dir.path("out") + " --report " + report + " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  CsvReader rep(report);
  rep.select({rep.column("samples"), rep.column("incl RMSE"), rep.column("QRI prec"),
              rep.column("QRI recall")});
  ASSERT_TRUE(rep.next());
  EXPECT_EQ(rep.value(0), 60000);
  EXPECT_LT(rep.value(1), 1e-9);
  EXPECT_EQ(rep.value(2), 1.0);
  EXPECT_EQ(rep.value(3), 1.0);
}

}  // namespace
}  // namespace fusegraph::eval
