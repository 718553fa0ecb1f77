// Scoring one estimate file against one ground-truth file (`fusegraph evaluate`).
//
// Estimate file: a csv_sink output (plugins/csv_sink/README.md): `t` and column groups named
// `<port>.<component>`. Used: a quaternion group `<q>.w,<q>.x,<q>.y,<q>.z` (sensor→world), or,
// when there is none, an Euler group `<e>.roll,<e>.pitch,<e>.yaw` (rad, ZYX); optionally a QRI
// column and an NIS column. Left empty in EstimateColumns, each is found by name: the one group
// of that shape, a column `qri` or `<port>.qri`, `nis` or `<port>.nis`; several candidates for
// one role is an error that lists them. NIS is scored only where the update gate (`gamma_theta`)
// is 1 when the file has that column.
// Truth file: `t,qw,qx,qy,qz` (sensor→ENU; empty cells = truth missing) and optionally
// `movement` (BROAD: 1 = counted in the metric; absent = every sample counts) and `quasi_static`
// (simulator labels for the QRI scores). A BROAD .csv.gz is its own truth file; a simulator raw
// log `<stem>.csv` has its truth in `<stem>_truth.csv` (fusegraph/sim/scenario.hpp).
// Rows are paired by time (|Δt| ≤ time_tolerance; both files ascending): estimate rows without a
// truth row, and counted samples whose estimate is missing (empty or NaN), are counted, not scored.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fusegraph/config_tree.hpp"
#include "fusegraph/eval/metrics.hpp"

namespace fusegraph::eval {

struct EstimateColumns {
  std::string quaternion;  // group prefix; empty: find it
  std::string euler;       // group prefix, used when there is no quaternion; empty: find it
  std::string qri;         // column; empty: find it; "-": none
  std::string nis;         // column; empty: find it; "-": none
  /// NIS only where this column is 1 (the update was made; filters may write NIS = 0 when they
  /// skip it). Empty: `gamma_theta` or `<port>.gamma_theta` if there is one; "-": every sample.
  std::string nis_gate;
};

struct EvaluationOptions {
  EstimateColumns columns;
  int nis_dof = 2;               // measurement dimension m of the NIS column
  double confidence = 0.95;      // NIS band
  double time_tolerance = 1e-6;  // s
};

struct TrialResult {
  std::string name;  // recording stem
  std::string estimate_path, truth_path;
  std::string orientation_columns, qri_column, nis_column, nis_gate_column;  // what was scored
  std::int64_t estimate_rows = 0;
  std::int64_t unmatched_rows = 0;    // estimate rows with no truth row at their time
  std::int64_t counted = 0;           // movement = 1 and truth present
  std::int64_t missing_estimate = 0;  // counted samples without a finite estimate
  OrientationErrors errors;           // over the counted samples with an estimate
  bool has_labels = false;
  DetectionCounts qri;
  NisStatistics nis;
};

/// The truth file of a recording: itself when its header has qw (BROAD), else `<stem>_truth.csv`
/// beside it (simulator). Throws std::runtime_error when neither exists.
std::string truth_path_for(const std::string& recording);
/// A recording's name: the file name without `.csv`/`.csv.gz`.
std::string recording_name(const std::string& recording);

/// Scores `estimate_csv` against `truth_csv`. Throws CsvError / std::runtime_error on bad files.
TrialResult evaluate_trial(const std::string& estimate_csv, const std::string& truth_csv,
                           const EvaluationOptions& options = {});

/// A Markdown table of per-trial figures (degrees) and the mean over the trials (the BROAD group
/// figure: the mean of the trial RMSEs).
std::string format_results(const std::vector<TrialResult>& trials);
/// The same as CSV (one row per trial, then `mean`).
std::string format_results_csv(const std::vector<TrialResult>& trials);

/// A reported metric of a trial: its title (table column, CSV/JSON key) and value (degrees for
/// angles, NaN when not available). metrics() is the one list evaluate and compare report.
struct Metric {
  const char* title;
  double (*value)(const TrialResult&);
};
const std::vector<Metric>& metrics();

/// The recordings named by files and folders (a folder: its *.csv and *.csv.gz except truth and
/// estimate files), sorted per folder. Throws if a name does not exist or nothing is found.
std::vector<std::string> find_recordings(const std::vector<std::string>& data);

/// Names of the nodes of `type` in a parsed pipeline config, in file order.
std::vector<std::string> nodes_of_type(const ConfigPtr& root, const std::string& type);

}  // namespace fusegraph::eval
