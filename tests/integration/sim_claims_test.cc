// The seed's central claim on simulated data (ALGORITHM §8.2 C1, issue 5): on the fast walk with
// heel-strike impacts the hybrid filter's pitch error is far below the standard Kalman filter's.
// Runs the real CLI: `fusegraph simulate`, then `fusegraph evaluate` with configs/sim/hybrid_triad
// and configs/standard_kf (same data, same noise settings). Measured when written (seed 1):
// hybrid pitch RMSE 0.399°, standard KF 1.523° (ratio 0.26); hybrid inclination RMSE 0.551°.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>

#include "fusegraph/io/csv.hpp"
#include "sim_test_util.hpp"

namespace fusegraph::sim {
namespace {

const std::string kBin = std::string(FUSEGRAPH_BINARY_DIR) + "/bin/fusegraph";
const std::string kSource = FUSEGRAPH_SOURCE_DIR;

/// One number of the first trial row of an evaluate --report CSV.
double report_value(const std::string& report, const std::string& column) {
  CsvReader in(report);
  in.select({in.column(column)});
  EXPECT_TRUE(in.next());
  return in.value(0);
}

TEST(SimClaims, HybridPitchErrorIsUnderAThirdOfTheStandardKfOnTheFastWalk) {
  testing::TempDir dir("claims");
  // The shipped scenario in the SI triad layout (the standard KF config reads gx..az).
  std::ifstream in(kSource + "/configs/scenarios/fast_walk_impacts.yaml");
  std::stringstream text;
  text << in.rdbuf();
  const std::string triad =
      std::regex_replace(text.str(), std::regex("layout: seed4"), "layout: triad");
  ASSERT_NE(triad, text.str());
  std::ofstream(dir.file("fast.yaml")) << triad;
  ASSERT_EQ(std::system((kBin + " simulate " + dir.file("fast.yaml") + " --out " +
                         dir.file("data") + " > /dev/null")
                            .c_str()),
            0);
  auto evaluate = [&](const std::string& config, const std::string& report) {
    const std::string cmd = kBin + " evaluate " + kSource + "/configs/" + config + " --data " +
                            dir.file("data") + " --out " + dir.file("out") + " --report " + report +
                            " > /dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  };
  evaluate("sim/hybrid_triad.yaml", dir.file("hybrid.csv"));
  evaluate("standard_kf.yaml", dir.file("kf.csv"));
  const double hybrid_pitch = report_value(dir.file("hybrid.csv"), "pitch RMSE");
  const double kf_pitch = report_value(dir.file("kf.csv"), "pitch RMSE");
  EXPECT_LT(hybrid_pitch, kf_pitch / 3.0) << "hybrid " << hybrid_pitch << "°, KF " << kf_pitch;
  EXPECT_LT(report_value(dir.file("hybrid.csv"), "incl RMSE"), 0.8);  // degrees; measured 0.551
  EXPECT_EQ(report_value(dir.file("hybrid.csv"), "samples"), 60000);
  // The gravity monitor finds the quasi-static phases (measured precision 0.88, recall 0.95).
  EXPECT_GT(report_value(dir.file("hybrid.csv"), "QRI prec"), 0.8);
  EXPECT_GT(report_value(dir.file("hybrid.csv"), "QRI recall"), 0.9);
}

}  // namespace
}  // namespace fusegraph::sim
