// The compare report (issue 14 item 3) through the built CLI, on three short simulated recordings
// with a trials.json of made-up groups beside them. Checks that
//  - results.md starts with the ranking, whose means, differences and wins equal a second
//    computation from the per-run rows of results.csv, and names each recording's best;
//  - group means appear only for groups of more than one run;
//  - heading and yaw columns are left out for 6D pipelines, shown with --yaw or for a pipeline
//    that reads a magnetometer (9D);
//  - `--set PIPELINE:node.param=value` changes only that pipeline, plain `--set` every one, and
//    an unknown PIPELINE is a usage error naming the pipelines;
//  - scripts/plot_results.py draws the figures, and its tables and inclination trace agree with
//    results.csv (tests/integration/plot_tables_check.py; skipped without matplotlib).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <string>
#include <vector>

#include "compare_test_util.hpp"
#include "sim_test_util.hpp"

namespace fusegraph {
namespace {

using namespace compare_testing;  // NOLINT(google-build-using-namespace)

const std::string kKf = kSource + "/configs/standard_kf.yaml";
const std::string kHybrid = kSource + "/configs/sim/hybrid_triad.yaml";
const std::vector<std::string> kRecordings = {"fast_walk_impacts", "slow_walk", "standing"};
const char* const kHeadingMetrics[] = {"head RMSE", "total RMSE", "yaw RMSE", "yaw max"};

class CompareReport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new sim::testing::TempDir("compare_report");
    simulate(dir_->str(), dir_->file("data"), {"slow_walk", "fast_walk_impacts", "standing"});
    // Groups as BROAD's trials.json gives them: "all" and "walk" hold more than one recording.
    std::ofstream(dir_->file("data/trials.json"))
        << R"({"slow_walk": {"groups": ["all", "walk", "slow"]},)"
        << R"( "fast_walk_impacts": {"groups": ["all", "walk", "fast"]},)"
        << R"( "standing": {"groups": ["all", "still"]}})";
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }

  /// Runs compare; returns its exit code. Output in <dir>/<out>, stdout and stderr beside it.
  static int compare(const std::string& args, const std::string& out) {
    const std::string cmd = kBin + " compare " + args + " --out " + dir_->file(out) + " > " +
                            dir_->file(out + ".stdout") + " 2> " + dir_->file(out + ".stderr");
    const int rc = std::system(cmd.c_str());
    return rc == -1 ? -1 : WEXITSTATUS(rc);
  }
  static std::string data(const std::string& recording = "") {
    return dir_->file(recording.empty() ? "data" : "data/" + recording + ".csv");
  }
  static sim::testing::TempDir* dir_;
};
sim::testing::TempDir* CompareReport::dir_ = nullptr;

// The ranking computed a second time, from the per-run rows of results.csv.
struct Ranking {
  std::map<std::string, double> mean;  // incl RMSE over the recordings
  std::map<std::string, int> wins;     // recordings where the pipeline is best
  std::string first;
};

void rank_from_rows(const Table& csv, const std::vector<std::string>& pipelines, Ranking* r) {
  for (const std::string& rec : kRecordings) {
    double best = INFINITY;
    for (const auto& p : pipelines)
      best = std::min(best, num(get(csv, p + "/" + rec, "incl RMSE")));
    for (const auto& p : pipelines) {
      const double v = num(get(csv, p + "/" + rec, "incl RMSE"));
      ASSERT_TRUE(std::isfinite(v)) << p << " on " << rec;
      r->mean[p] += v / static_cast<double>(kRecordings.size());
      r->wins[p] += v == best ? 1 : 0;
    }
  }
  r->first = r->mean["standard_kf"] < r->mean["hybrid_triad"] ? "standard_kf" : "hybrid_triad";
}

// results.md's ranking table against the second computation, and results.csv's mean rows.
void expect_ranking_table(const std::string& md, const Table& csv, Ranking r) {
  // The ranking comes first.
  EXPECT_LT(md.find("## Ranking by incl RMSE"), md.find("## Runs")) << md;
  const MdTable ranking = md_table(md, "## Ranking");
  ASSERT_EQ(ranking.rows.size(), 2u) << md;
  EXPECT_EQ(ranking.at(ranking.rows[0], "pipeline"), r.first);
  for (std::size_t k = 0; k < ranking.rows.size(); ++k) {
    const auto& row = ranking.rows[k];
    const std::string p = ranking.at(row, "pipeline");
    EXPECT_EQ(ranking.at(row, "rank"), std::to_string(k + 1));
    EXPECT_NEAR(num(ranking.at(row, "incl RMSE")), r.mean[p], 5.0001e-4) << p;
    const std::string delta = ranking.at(row, "Δ to best");
    if (k == 0) {
      EXPECT_EQ(delta, "best");
    } else {
      EXPECT_NEAR(num(delta), r.mean[p] - r.mean[r.first], 5.0001e-4) << p;
      EXPECT_GT(num(delta), 0.0);
    }
    EXPECT_EQ(ranking.at(row, "wins"), std::to_string(r.wins[p]) + " of 3") << p;
    EXPECT_EQ(ranking.at(row, "recordings"), "3");
    // The mean row of results.csv is the same number.
    EXPECT_NEAR(num(get(csv, p + "/mean", "incl RMSE")), r.mean[p], 1e-7 * r.mean[p]) << p;
  }
}

// Per recording: each pipeline's value and the best named.
void expect_per_recording_table(const std::string& md, const Table& csv) {
  const MdTable per = md_table(md, "## incl RMSE per recording");
  ASSERT_EQ(per.rows.size(), 3u) << md;
  for (const auto& row : per.rows) {
    const std::string rec = per.at(row, "recording");
    const double kf = num(get(csv, "standard_kf/" + rec, "incl RMSE"));
    const double hy = num(get(csv, "hybrid_triad/" + rec, "incl RMSE"));
    EXPECT_NEAR(num(per.at(row, "standard_kf")), kf, 5.0001e-4) << rec;
    EXPECT_EQ(per.at(row, "best"), kf < hy ? "standard_kf" : "hybrid_triad") << rec;
    EXPECT_NEAR(num(per.at(row, "Δ 2nd")), std::abs(kf - hy), 5.0001e-4) << rec;
  }
}

// Groups: "walk" (2 runs) is a mean row; "all" holds every recording, so the Markdown names it
// instead of repeating the mean; one-run groups appear nowhere.
void expect_group_means(const std::string& md, const Table& csv,
                        const std::vector<std::string>& pipelines) {
  const MdTable means = md_table(md, "## Means per pipeline");
  std::vector<std::string> scopes;
  for (const auto& row : means.rows) scopes.push_back(means.at(row, "over"));
  EXPECT_EQ(std::count(scopes.begin(), scopes.end(), "mean"), 2) << md;
  EXPECT_EQ(std::count(scopes.begin(), scopes.end(), "walk"), 2) << md;
  EXPECT_EQ(scopes.size(), 4u) << md;
  EXPECT_NE(md.find("(their mean is its mean row): all."), std::string::npos) << md;
  for (const auto& p : pipelines) {
    EXPECT_EQ(get(csv, p + "/group:walk", "samples"), "2");
    EXPECT_EQ(get(csv, p + "/group:all", "samples"), "3");
    for (const char* single : {"slow", "fast", "still"}) {
      EXPECT_EQ(csv.count(p + "/group:" + single), 0u) << p << " group " << single;
      EXPECT_EQ(md.find("| " + p + " | " + single + " |"), std::string::npos) << md;
    }
  }
}

// Both pipelines are 6D: no heading or yaw columns in the Markdown (the CSV keeps them all).
void expect_no_heading_columns(const std::string& md, const Table& csv) {
  const MdTable runs = md_table(md, "## Runs");
  const MdTable means = md_table(md, "## Means per pipeline");
  EXPECT_TRUE(runs.has("incl RMSE") && runs.has("roll RMSE") && runs.has("pitch max"));
  for (const char* m : kHeadingMetrics) {
    EXPECT_FALSE(runs.has(m)) << m;
    EXPECT_FALSE(means.has(m)) << m;
    EXPECT_FALSE(get(csv, "standard_kf/slow_walk", m).empty()) << m;
  }
  EXPECT_EQ(get(csv, "standard_kf/slow_walk", "sensors"), "6D");
}

TEST_F(CompareReport, RankingMatchesThePerRunRowsAndGroupsNeedTwoRuns) {
  ASSERT_EQ(compare(kKf + " " + kHybrid + " --data " + data(), "two"), 0);
  const Table csv = csv_table(slurp(dir_->file("two/results.csv")), 2);
  const std::string md = slurp(dir_->file("two/results.md"));
  const std::vector<std::string> pipelines = {"standard_kf", "hybrid_triad"};
  Ranking ranking;
  ASSERT_NO_FATAL_FAILURE(rank_from_rows(csv, pipelines, &ranking));
  ASSERT_NO_FATAL_FAILURE(expect_ranking_table(md, csv, ranking));
  ASSERT_NO_FATAL_FAILURE(expect_per_recording_table(md, csv));
  expect_group_means(md, csv, pipelines);
  expect_no_heading_columns(md, csv);
  // The end of stdout is the ranking table.
  EXPECT_NE(slurp(dir_->file("two.stdout")).find("| 1 | " + ranking.first + " |"),
            std::string::npos);
}

TEST_F(CompareReport, YawColumnsOnlyWhenAskedForOrForAMagnetometerPipeline) {
  ASSERT_EQ(compare(kKf + " --yaw --data " + data("slow_walk"), "yaw"), 0);
  const MdTable asked = md_table(slurp(dir_->file("yaw/results.md")), "## Runs");
  ASSERT_EQ(asked.rows.size(), 1u);
  for (const char* m : kHeadingMetrics) {
    ASSERT_TRUE(asked.has(m)) << m;
    EXPECT_TRUE(std::isfinite(num(asked.at(asked.rows[0], m)))) << m;
  }
  // A copy of the KF whose source also reads a magnetometer output: 9D.
  std::string mag = slurp(kKf);
  mag = std::regex_replace(mag,
                           std::regex("(\\n *)accel: (\\{type: vector3, columns: \\[ax, ay, "
                                      "az\\]\\})"),
                           "$1accel: $2$1mag: {type: vector3, columns: [ax, ay, az]}");
  ASSERT_NE(mag.find("mag: {type"), std::string::npos);
  std::ofstream(dir_->file("kf_mag.yaml")) << mag;
  ASSERT_EQ(compare(kKf + " " + dir_->file("kf_mag.yaml") + " --data " + data("slow_walk"), "mag"),
            0)
      << slurp(dir_->file("mag.stderr"));
  const MdTable mixed = md_table(slurp(dir_->file("mag/results.md")), "## Runs");
  ASSERT_EQ(mixed.rows.size(), 2u);
  for (const auto& row : mixed.rows) {
    const bool nine = mixed.at(row, "pipeline") == "kf_mag";
    EXPECT_EQ(mixed.at(row, "sensors"), nine ? "9D" : "6D");
    for (const char* m : kHeadingMetrics) {
      ASSERT_TRUE(mixed.has(m)) << m;
      // The 6D pipeline's heading cells stay empty without --yaw.
      EXPECT_EQ(std::isfinite(num(mixed.at(row, m))), nine) << m;
    }
  }
  EXPECT_EQ(get(csv_table(slurp(dir_->file("mag/results.csv")), 2), "kf_mag/slow_walk", "sensors"),
            "9D");
}

TEST_F(CompareReport, SetTargetsOnePipelineAndAnUnknownOneIsAUsageError) {
  const std::string rec = " --data " + data("slow_walk");
  ASSERT_EQ(compare(kKf + rec, "base"), 0);
  ASSERT_EQ(compare(kKf + " " + kKf + rec + " --set standard_kf_2:kf.sigma_accel=0.2", "one"), 0)
      << slurp(dir_->file("one.stderr"));
  ASSERT_EQ(compare(kKf + " " + kKf + rec + " --set kf.sigma_accel=0.2", "all"), 0);
  const Table base = csv_table(slurp(dir_->file("base/results.csv")), 2);
  const Table one = csv_table(slurp(dir_->file("one/results.csv")), 2);
  const Table all = csv_table(slurp(dir_->file("all/results.csv")), 2);
  for (const char* m : {"incl RMSE", "roll RMSE", "pitch max", "mean NIS"}) {
    const std::string untouched = get(base, "standard_kf/slow_walk", m);
    EXPECT_EQ(get(one, "standard_kf/slow_walk", m), untouched) << m;
    EXPECT_NE(get(one, "standard_kf_2/slow_walk", m), untouched) << m;
    EXPECT_EQ(get(all, "standard_kf/slow_walk", m), get(one, "standard_kf_2/slow_walk", m)) << m;
    EXPECT_EQ(get(all, "standard_kf_2/slow_walk", m), get(one, "standard_kf_2/slow_walk", m)) << m;
  }
  // An unknown pipeline: usage error (2) naming the pipelines, nothing run.
  EXPECT_EQ(compare(kKf + " " + kKf + rec + " --set kalman:kf.sigma_accel=0.2", "bad"), 2);
  const std::string err = slurp(dir_->file("bad.stderr"));
  EXPECT_NE(err.find("unknown pipeline 'kalman'"), std::string::npos) << err;
  EXPECT_NE(err.find("the pipelines are: standard_kf, standard_kf_2"), std::string::npos) << err;
  EXPECT_FALSE(std::filesystem::exists(dir_->file("bad/results.csv")));
}

TEST_F(CompareReport, PlotScriptDrawsEveryFigure) {
  if (std::system("/usr/bin/python3 -c 'import matplotlib, numpy' 2> /dev/null") != 0) {
    GTEST_SKIP() << "/usr/bin/python3 lacks matplotlib or numpy (scripts/setup installs them)";
  }
  ASSERT_EQ(compare(kKf + " " + kHybrid + " --plots --data " + data(), "plots"), 0)
      << slurp(dir_->file("plots.stderr"));
  for (const std::string& rec : kRecordings) {
    for (const char* figure : {"euler", "standard_kf", "hybrid_triad"}) {
      const std::string png = dir_->file("plots/figures/" + rec + "__" + figure + ".png");
      EXPECT_TRUE(std::filesystem::exists(png)) << png;
    }
  }
  // The script's tables and angles: its reader against the csv module, its inclination trace
  // against results.csv's incl RMSE, unwrapping and thinning (tests/integration/
  // plot_tables_check.py prints what fails).
  const std::string check =
      "/usr/bin/python3 " + kSource + "/tests/integration/plot_tables_check.py " + kSource +
      "/scripts " + dir_->file("plots/results.csv") + " > " + dir_->file("check.txt") + " 2>&1";
  EXPECT_EQ(std::system(check.c_str()), 0) << slurp(dir_->file("check.txt"));
}

}  // namespace
}  // namespace fusegraph
