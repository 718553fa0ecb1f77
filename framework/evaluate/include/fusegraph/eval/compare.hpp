// `fusegraph compare` as a library (COMPARE.md): the runs (one pipeline on one recording, as the
// CLI and the Python package's compare_run make them), and the results tables.
//
// One row per pipeline × recording (a run), then per pipeline the mean over its successful runs
// and, for BROAD recordings with trials.json beside them, the mean over each group's trials (the
// BROAD group figure) for the groups that hold more than one of its runs. Pipelines are ranked by
// ranked_metric(). The same numbers are written three ways:
//   Markdown (ranking first, rounded to 3 decimals, failures listed; compare_markdown.cc),
//   CSV (%.9g, empty = not available) and JSON (%.9g, null = not available).
// Metric names are those of `fusegraph evaluate --report`.
#pragma once

#include <string>
#include <vector>

#include "fusegraph/eval/trial.hpp"

namespace fusegraph::eval {

struct CompareRun {
  std::string pipeline;   // unique name of the config (its file stem)
  std::string config;     // config path
  std::string recording;  // recording name (file stem)
  std::string recording_path, estimate_path, truth_path;
  std::vector<std::string> groups;  // BROAD groups of the recording (trials.json), if any
  /// The pipeline reads a magnetometer (9D); otherwise it is 6D and its heading (yaw) is
  /// unobservable, so the heading metrics are not meaningful.
  bool magnetometer = false;
  bool ok = false;
  std::string error;  // when !ok
  double seconds = 0.0;
  TrialResult result;
  /// The metric values, one per compare_metrics(); empty: computed from `result`. Set when a run
  /// is rebuilt from a results row (the Python package), whose TrialResult is not kept.
  std::vector<double> values;
};

/// A metric of a run: title (CSV/JSON key, same as evaluate's report) and value (degrees for
/// angles, NaN when not available).
using CompareMetric = eval::Metric;
const std::vector<CompareMetric>& compare_metrics();
/// compare_metrics()[metric] of a run (its `values` when set, else from its result).
double compare_value(const CompareRun& run, std::size_t metric);
/// The metric pipelines are ranked by: "incl RMSE", the BROAD figure, which needs no heading and
/// so scores 6D and 9D filters alike (lower is better).
const CompareMetric& ranked_metric();
/// The metrics that depend on the heading: head RMSE, total RMSE, yaw RMSE, yaw max.
bool heading_metric(const std::string& title);

/// Means of every metric over a set of runs (finite values only) and how many runs they cover.
struct CompareMean {
  std::string pipeline;
  std::string scope;  // "mean" (all recordings) or the group name
  int runs = 0;
  std::vector<double> values;           // one per compare_metrics()
  std::vector<std::string> recordings;  // the runs averaged
};
/// Per pipeline (in `pipelines` order): the mean over its successful runs, then one per group
/// that holds more than one of them (a one-run group would only repeat that run).
std::vector<CompareMean> compare_means(const std::vector<CompareRun>& runs,
                                       const std::vector<std::string>& pipelines);

/// One line of the ranking.
struct CompareRank {
  std::string pipeline;
  int runs = 0;          // recordings with a finite ranked metric
  double mean = 0.0;     // of the ranked metric over those recordings (NaN when none)
  double to_best = 0.0;  // mean − the first-ranked mean
  int wins = 0;          // recordings on which it has the lowest value (each tied one wins)
  int contested = 0;     // recordings on which some pipeline has a value
};
/// Ranked order: pipelines with a value on every contested recording first, by mean (ascending),
/// then the others by mean, then those without any value.
std::vector<CompareRank> compare_ranking(const std::vector<CompareRun>& runs,
                                         const std::vector<std::string>& pipelines);

struct ReportOptions {
  bool yaw = false;  // show the heading metrics of 6D pipelines too (--yaw)
};

std::string compare_markdown(const std::vector<CompareRun>& runs,
                             const std::vector<CompareMean>& means,
                             const std::vector<CompareRank>& ranking, const ReportOptions& options);
std::string compare_csv(const std::vector<CompareRun>& runs, const std::vector<CompareMean>& means);
std::string compare_json(const std::vector<CompareRun>& runs, const std::vector<CompareMean>& means,
                         const std::vector<CompareRank>& ranking);
/// The ranking table, also printed at the end of a compare.
std::string compare_ranking_table(const std::vector<CompareRank>& ranking);

/// "Ranking by incl RMSE (degrees, mean over recordings):" and the table, as compare prints it.
std::string compare_ranking_text(const std::vector<CompareRank>& ranking);

/// Shared by the writers: `v` formatted, or `missing` when not finite.
std::string compare_number(double v, const char* format, const char* missing);

// --- Running (the CLI's code path, shared with the Python package's compare_run) ---

/// Unique pipeline names: the config file stems, with `_2`, `_3` ... on repeats.
std::vector<std::string> compare_pipeline_names(const std::vector<std::string>& configs);

/// One `--set`: `PIPELINE:node.param=value` targets that pipeline, `node.param=value` (no ':'
/// before the '=') every pipeline.
struct CompareOverride {
  bool targeted = false;
  std::string pipeline;  // when targeted
  std::string assignment;
  /// Whether it applies to `name`.
  bool applies_to(const std::string& name) const { return !targeted || pipeline == name; }
};
CompareOverride split_compare_override(const std::string& text);
/// Every `--set`; throws std::invalid_argument when one names a pipeline not in `pipelines`.
std::vector<CompareOverride> parse_compare_overrides(const std::vector<std::string>& sets,
                                                     const std::vector<std::string>& pipelines);

/// Whether a pipeline reads a magnetometer (9D): a csv_source output reading a column mx, my or
/// mz, or named mag...; false when the config cannot be read (its runs then fail, saying why).
bool reads_magnetometer(const std::string& config);
/// BROAD groups of a recording named `name` from trials.json beside it (empty when none).
std::vector<std::string> broad_groups(const std::string& recording, const std::string& name);

/// A run as compare lays it out: `pipeline` on `recording_path`, its estimate written to
/// `<out_dir>/<pipeline>__<recording>.csv` (absolute), groups read (a failure to read them is
/// the run's error: it is then not run).
CompareRun prepare_compare_run(const std::string& config, const std::string& pipeline,
                               const std::string& recording_path, const std::string& out_dir,
                               bool magnetometer);
/// Runs and scores one prepared run (does nothing when it already has an error): builds its
/// Graph with the csv_source reading the recording, the csv_sink writing the estimate, every
/// imu_model reading `<stem>_calibration.yaml` when there is one, and the overrides that apply to
/// its pipeline. Never throws: a failure is `ok = false` and `error`. Thread safe: graph
/// construction (plugin scan, dlopen) is serialised by a mutex, running and scoring are not.
void run_compare(CompareRun& run, const std::vector<CompareOverride>& overrides,
                 const EvaluationOptions& options);

/// Writes results.md, results.csv and results.json into `out_dir` (created), atomically, from
/// `runs` in the CLI's order (pipelines in `pipelines` order, recordings in find_recordings
/// order); returns compare_ranking_text().
std::string write_compare_report(const std::vector<CompareRun>& runs,
                                 const std::vector<std::string>& pipelines,
                                 const std::string& out_dir, const ReportOptions& options);

}  // namespace fusegraph::eval
