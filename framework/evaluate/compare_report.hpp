// The results table of `fusegraph compare` (private to the compare_cli target).
//
// One row per pipeline × recording (a run), then per pipeline the mean over its successful runs
// and, for BROAD recordings with trials.json beside them, the mean over each group's trials (the
// BROAD group figure). The same numbers are written three ways:
//   Markdown (rounded to 3 decimals, failures listed), CSV (%.9g, empty = not available) and
//   JSON (%.9g, null = not available). Metric names are those of `fusegraph evaluate --report`.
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
  bool ok = false;
  std::string error;  // when !ok
  double seconds = 0.0;
  TrialResult result;
};

/// A metric of a run: title (CSV/JSON key, same as evaluate's report) and value (degrees for
/// angles, NaN when not available).
using CompareMetric = eval::Metric;
const std::vector<CompareMetric>& compare_metrics();

/// Means of every metric over a set of runs (finite values only) and how many runs they cover.
struct CompareMean {
  std::string pipeline;
  std::string scope;  // "mean" (all recordings) or the group name
  int runs = 0;
  std::vector<double> values;  // one per compare_metrics()
};
/// Per pipeline (in `pipelines` order): the mean over its successful runs, then one per group.
std::vector<CompareMean> compare_means(const std::vector<CompareRun>& runs,
                                       const std::vector<std::string>& pipelines);

std::string compare_markdown(const std::vector<CompareRun>& runs,
                             const std::vector<CompareMean>& means);
std::string compare_csv(const std::vector<CompareRun>& runs, const std::vector<CompareMean>& means);
std::string compare_json(const std::vector<CompareRun>& runs,
                         const std::vector<CompareMean>& means);
/// The short table printed at the end: per pipeline, the mean over all recordings.
std::string compare_summary(const std::vector<CompareMean>& means);

}  // namespace fusegraph::eval
