// Scoring files (framework/evaluate/include/fusegraph/eval/trial.hpp); `fusegraph evaluate` end
// to end is tests/integration/evaluate_cli_test.cc.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>

#include "fusegraph/eval/trial.hpp"
#include "fusegraph/io/csv.hpp"
#include "fusegraph/math/rotation.hpp"
#include "fusegraph_test_support.hpp"

namespace fusegraph::eval {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = std::numbers::pi / 180.0;
const double kNaN = std::nan("");

using test_support::TempDir;

TEST(EvalTrial, ScoresOnlyMovementSamplesWithTruthAndPairsRowsByTime) {
  TempDir dir("fusegraph_eval");
  std::mt19937_64 rng(8);
  std::normal_distribution<double> n;
  CsvWriter truth(dir.path("rec.csv"), {"t", "gx", "qw", "qx", "qy", "qz", "movement"});
  CsvWriter est(dir.path("est.csv"), {"t", "q.w", "q.x", "q.y", "q.z", "monitor.qri", "nis"});
  const Eigen::Quaterniond tilt(Eigen::AngleAxisd(3 * kDeg, Eigen::Vector3d::UnitX()));
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(40 * kDeg, Eigen::Vector3d::UnitY()));
  for (int k = 0; k < 1000; ++k) {
    const double t = 0.01 * k;
    const Eigen::Quaterniond q = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
    const bool moving = k >= 100;         // 900 movement samples...
    const bool truth_lost = k % 10 == 3;  // ...of which 90 have no truth
    const Eigen::Vector4d tq = truth_lost ? Eigen::Vector4d::Constant(kNaN) : rotation::to_wxyz(q);
    truth.write_row(std::vector<double>{t, 0.0, tq(0), tq(1), tq(2), tq(3), moving ? 1.0 : 0.0});
    if (k == 500) continue;  // an estimate row missing: its truth row is simply not paired
    // 3° inclination error where scored, 40° where not (must not count).
    const Eigen::Quaterniond e = (moving ? tilt : turn) * q;
    const bool lost = k == 700;  // an empty estimate: counted as missing, not scored
    const Eigen::Vector4d ev = lost ? Eigen::Vector4d::Constant(kNaN) : rotation::to_wxyz(e);
    est.write_row(std::vector<double>{t, ev(0), ev(1), ev(2), ev(3), 1.0, 2.0});
  }
  est.write_row(std::vector<double>{20.0, 1, 0, 0, 0, 1.0, 2.0});  // beyond the truth
  truth.commit();
  est.commit();

  EXPECT_EQ(truth_path_for(dir.path("rec.csv")), dir.path("rec.csv"));  // BROAD-style
  const TrialResult r = evaluate_trial(dir.path("est.csv"), dir.path("rec.csv"));
  EXPECT_EQ(r.name, "rec");
  EXPECT_EQ(r.estimate_rows, 1000);
  EXPECT_EQ(r.unmatched_rows, 1);
  EXPECT_EQ(r.counted, 900 - 90 - 1);  // k = 500 has no estimate row
  EXPECT_EQ(r.missing_estimate, 1);
  EXPECT_EQ(r.errors.inclination.count(), 808);
  EXPECT_NEAR(r.errors.inclination.rms(), 3 * kDeg, 1e-9);
  EXPECT_NEAR(r.errors.heading.rms(), 0.0, 1e-6);
  EXPECT_EQ(r.orientation_columns, "q.{w,x,y,z}");
  EXPECT_EQ(r.qri_column, "monitor.qri");
  EXPECT_FALSE(r.has_labels);     // no quasi_static column in the truth
  EXPECT_EQ(r.nis.count(), 999);  // every paired row with a finite NIS
  EXPECT_DOUBLE_EQ(r.nis.mean(), 2.0);
  EXPECT_EQ(r.nis_gate_column, "");
}

TEST(EvalTrial, SimulatorTruthLabelsScoreTheQri) {
  TempDir dir("fusegraph_eval");
  {
    CsvWriter raw(dir.path("walk.csv"), {"t", "gx"});
    CsvWriter truth(dir.path("walk_truth.csv"), {"t", "qw", "qx", "qy", "qz", "quasi_static"});
    CsvWriter est(dir.path("est.csv"),
                  {"t", "hybrid.euler.roll", "hybrid.euler.pitch", "hybrid.euler.yaw", "qri",
                   "hybrid.nis", "hybrid.gamma_theta"});
    for (int k = 0; k < 100; ++k) {
      const double t = 0.005 * k;
      raw.write_row(std::vector<double>{t, 0.0});
      const Eigen::Vector3d e(0.1, -0.2, 0.3);
      const Eigen::Vector4d q = rotation::to_wxyz(rotation::euler_to_quaternion<double>(e));
      const bool label = k < 60;
      truth.write_row(std::vector<double>{t, q(0), q(1), q(2), q(3), label ? 1.0 : 0.0});
      // Predicts quasi-static for k < 50 and 70 ≤ k < 80: TP 50, FN 10, FP 10, TN 30.
      const bool qri = k < 50 || (k >= 70 && k < 80);
      // NIS 3 where the update was made, 0 (a skipped update) elsewhere: only the 3s count.
      est.write_row(std::vector<double>{t, e(0) + 2 * kDeg, e(1), e(2), qri ? 1.0 : 0.0,
                                        qri ? 3.0 : 0.0, qri ? 1.0 : 0.0});
    }
    raw.commit();
    truth.commit();
    est.commit();
  }
  EXPECT_EQ(truth_path_for(dir.path("walk.csv")), dir.path("walk_truth.csv"));
  const TrialResult r = evaluate_trial(dir.path("est.csv"), dir.path("walk_truth.csv"));
  EXPECT_EQ(r.name, "walk");
  EXPECT_EQ(r.orientation_columns, "hybrid.euler.{roll,pitch,yaw}");
  ASSERT_TRUE(r.has_labels);
  EXPECT_DOUBLE_EQ(r.qri.precision(), 50.0 / 60.0);
  EXPECT_DOUBLE_EQ(r.qri.recall(), 50.0 / 60.0);
  EXPECT_NEAR(r.errors.roll.rms(), 2 * kDeg, 1e-9);
  EXPECT_NEAR(r.errors.roll.max_abs(), 2 * kDeg, 1e-9);
  EXPECT_EQ(r.nis_gate_column, "hybrid.gamma_theta");
  EXPECT_EQ(r.nis.count(), 60);
  EXPECT_DOUBLE_EQ(r.nis.mean(), 3.0);
  EvaluationOptions ungated;
  ungated.columns.nis_gate = "-";
  EXPECT_EQ(evaluate_trial(dir.path("est.csv"), dir.path("walk_truth.csv"), ungated).nis.count(),
            100);
  const std::string table = format_results({r, r});
  EXPECT_NE(table.find("| walk | 100 |"), std::string::npos) << table;
  EXPECT_NE(table.find("**mean** (2 trials)"), std::string::npos) << table;
}

TEST(EvalTrial, AmbiguousOrMissingOrientationColumnsAreErrors) {
  TempDir dir("fusegraph_eval");
  {
    CsvWriter est(dir.path("est.csv"),
                  {"t", "a.w", "a.x", "a.y", "a.z", "b.w", "b.x", "b.y", "b.z"});
    est.write_row(std::vector<double>{0, 1, 0, 0, 0, 1, 0, 0, 0});
    est.commit();
    CsvWriter truth(dir.path("truth.csv"), {"t", "qw", "qx", "qy", "qz"});
    truth.write_row(std::vector<double>{0, 1, 0, 0, 0});
    truth.commit();
  }
  EXPECT_THROW(evaluate_trial(dir.path("est.csv"), dir.path("truth.csv")), std::runtime_error);
  EvaluationOptions o;
  o.columns.quaternion = "b";
  EXPECT_EQ(evaluate_trial(dir.path("est.csv"), dir.path("truth.csv"), o).errors.total.count(), 1);
  EXPECT_THROW(truth_path_for(dir.path("est.csv")), std::runtime_error);  // no truth anywhere
}

const std::string kBroad = std::string(FUSEGRAPH_SHARED_DATA_DIR) + "/broad";
const std::string kTrial = kBroad + "/02_undisturbed_slow_rotation_B.csv.gz";

TEST(EvalTrial, BroadTrialAgainstItselfRotatedInHeading) {
  if (!fs::exists(kTrial)) GTEST_SKIP() << "BROAD data not found at " << kBroad;
  TempDir dir("fusegraph_eval");
  // The estimate: BROAD's own truth turned 10° about the world vertical → heading 10°, incl 0.
  CsvReader in(kTrial);
  in.select({in.column("t"), in.column("qw"), in.column("qx"), in.column("qy"), in.column("qz"),
             in.column("movement")});
  CsvWriter est(dir.path("est.csv"), {"t", "q.w", "q.x", "q.y", "q.z"});
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(10 * kDeg, Eigen::Vector3d::UnitZ()));
  std::int64_t expected = 0;
  while (in.next()) {
    const Eigen::Quaterniond q(in.value(1), in.value(2), in.value(3), in.value(4));
    const Eigen::Quaterniond e = turn * q;
    est.write_row(std::vector<double>{in.value(0), e.w(), e.x(), e.y(), e.z()});
    expected += (in.value(5) == 1.0 && std::isfinite(in.value(1))) ? 1 : 0;
  }
  est.commit();
  const TrialResult r = evaluate_trial(dir.path("est.csv"), truth_path_for(kTrial));
  EXPECT_EQ(r.name, "02_undisturbed_slow_rotation_B");
  EXPECT_GT(expected, 10000);
  EXPECT_EQ(r.counted, expected);
  EXPECT_EQ(r.missing_estimate, 0);
  EXPECT_EQ(r.unmatched_rows, 0);
  EXPECT_NEAR(r.errors.heading.rms(), 10 * kDeg, 1e-9);
  EXPECT_LT(r.errors.inclination.rms(), 1e-6);
}

}  // namespace
}  // namespace fusegraph::eval
