// results.md of `fusegraph compare`: the ranking, the ranked metric per recording with its
// winner, the runs, the means and the failures (fusegraph/eval/compare.hpp, COMPARE.md).
#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "fusegraph/eval/compare.hpp"

namespace fusegraph::eval {
namespace {

std::string one_line(std::string s) {
  for (char& c : s) c = (c == '\n' || c == '|') ? ' ' : c;
  return s;
}

std::string join(const std::vector<std::string>& v) {
  std::string out;
  for (const std::string& s : v) out += (out.empty() ? "" : ", ") + s;
  return out;
}

std::string cell(double v) { return compare_number(v, "%.3f", "–"); }

/// The metric columns of the runs and means tables: those with a value in some run, without the
/// heading metrics when no pipeline reads a magnetometer (unless asked for).
struct Columns {
  std::vector<std::size_t> shown;
  std::vector<std::string> empty, heading;  // left out, for the note under the table
  bool show_heading = false;
};

Columns choose_columns(const std::vector<CompareRun>& runs, const ReportOptions& options) {
  const auto& metrics = compare_metrics();
  Columns c;
  c.show_heading = options.yaw || std::any_of(runs.begin(), runs.end(),
                                              [](const CompareRun& r) { return r.magnetometer; });
  for (std::size_t i = 0; i < metrics.size(); ++i) {
    const bool any = std::any_of(runs.begin(), runs.end(), [&](const CompareRun& r) {
      return r.ok && std::isfinite(compare_value(r, i));
    });
    if (!any) {
      c.empty.push_back(metrics[i].title);
    } else if (!c.show_heading && heading_metric(metrics[i].title)) {
      c.heading.push_back(metrics[i].title);
    } else {
      c.shown.push_back(i);
    }
  }
  return c;
}

/// A metric cell of a 6D pipeline: "–" for the heading metrics unless asked for.
std::string metric_cell(double v, const std::string& title, bool magnetometer,
                        const ReportOptions& options) {
  if (heading_metric(title) && !magnetometer && !options.yaw) return "–";
  return cell(v);
}

bool magnetometer_of(const std::vector<CompareRun>& runs, const std::string& pipeline) {
  for (const CompareRun& r : runs) {
    if (r.pipeline == pipeline) return r.magnetometer;
  }
  return false;
}

/// The ranked metric per recording, one column per pipeline, and the recording's best.
std::string per_recording(const std::vector<CompareRun>& runs,
                          const std::vector<CompareRank>& ranking) {
  const CompareMetric& metric = ranked_metric();
  std::vector<std::string> recordings;  // in run order
  std::map<std::string, std::map<std::string, double>> value;
  for (const CompareRun& r : runs) {
    if (std::find(recordings.begin(), recordings.end(), r.recording) == recordings.end())
      recordings.push_back(r.recording);
    if (r.ok) value[r.recording][r.pipeline] = compare_value(r, 0);
  }
  std::string out = std::string("## ") + metric.title + " per recording (degrees)\n\n| recording |";
  std::string rule = "|---|";
  for (const CompareRank& p : ranking) {
    out += " " + p.pipeline + " |";
    rule += "---:|";
  }
  out += " best | Δ 2nd |\n" + rule + "---|---:|\n";
  for (const std::string& rec : recordings) {
    out += "| " + rec + " |";
    std::vector<std::pair<double, std::string>> finite;
    for (const CompareRank& p : ranking) {
      const auto it = value[rec].find(p.pipeline);
      const double v = it == value[rec].end() ? std::nan("") : it->second;
      out += " " + cell(v) + " |";
      if (std::isfinite(v)) finite.emplace_back(v, p.pipeline);
    }
    std::stable_sort(finite.begin(), finite.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<std::string> best;
    for (const auto& [v, p] : finite) {
      if (v == finite.front().first) best.push_back(p);
    }
    const double second = best.size() < finite.size() ? finite[best.size()].first : std::nan("");
    out += " " + (best.empty() ? std::string("–") : join(best)) + " | " +
           (finite.empty() ? std::string("–")
                           : compare_number(second - finite.front().first, "%+.3f", "–")) +
           " |\n";
  }
  return out;
}

}  // namespace

std::string compare_markdown(const std::vector<CompareRun>& runs,
                             const std::vector<CompareMean>& means,
                             const std::vector<CompareRank>& ranking,
                             const ReportOptions& options) {
  const auto& metrics = compare_metrics();
  std::set<std::string> recordings;
  for (const CompareRun& r : runs) recordings.insert(r.recording);
  std::string out =
      "# fusegraph compare: " + std::to_string(ranking.size()) + " pipelines × " +
      std::to_string(recordings.size()) + " recordings\n\n## Ranking by " + ranked_metric().title +
      " (degrees, mean over recordings; lower is better)\n\n" + compare_ranking_table(ranking) +
      "\nΔ to best: the difference of the mean to the first-ranked. wins: the "
      "recordings on which the pipeline has the lowest value (a tie is a win for "
      "each). A pipeline without a value on some recording (failed run) is ranked "
      "after those with a value on all.\n\n" +
      per_recording(runs, ranking);

  const Columns columns = choose_columns(runs, options);
  std::string header, rule;
  for (const std::size_t i : columns.shown) {
    header += std::string(" ") + metrics[i].title + " |";
    rule += "---:|";
  }
  out += "\n## Runs (angles in degrees)\n\n| pipeline | sensors | recording | status | samples |" +
         header + "\n|---|---|---|---|---:|" + rule + "\n";
  for (const CompareRun& r : runs) {
    out += "| " + r.pipeline + " | " + (r.magnetometer ? "9D" : "6D") + " | " + r.recording +
           " | " + (r.ok ? "ok" : "FAILED") + " | " +
           (r.ok ? std::to_string(r.result.counted - r.result.missing_estimate) : "") + " |";
    for (const std::size_t i : columns.shown) {
      out += " " +
             (r.ok ? metric_cell(compare_value(r, i), metrics[i].title, r.magnetometer, options)
                   : std::string("–")) +
             " |";
    }
    out += "\n";
  }
  if (!columns.heading.empty()) {
    out += "\nLeft out: " + join(columns.heading) +
           ": no pipeline reads a magnetometer (6D), so the heading (yaw) is unobservable and "
           "these are not meaningful; `--yaw` shows them.\n";
  } else if (!options.yaw && std::any_of(runs.begin(), runs.end(),
                                         [](const CompareRun& r) { return !r.magnetometer; })) {
    out +=
        "\nHeading metrics are shown as – for the 6D pipelines (no magnetometer); `--yaw` "
        "shows them.\n";
  }
  if (!columns.empty.empty()) {
    out += "\nNo run has a value for: " + join(columns.empty) + ".\n";
  }

  out +=
      "\n## Means per pipeline (over recordings; per BROAD group of more than one run where "
      "trials.json exists)\n\n| pipeline | over | runs |" +
      header + "\n|---|---|---:|" + rule + "\n";
  std::map<std::string, std::vector<std::string>> same_as_mean;  // group -> pipelines
  std::map<std::string, std::vector<std::string>> all_of;        // pipeline -> its recordings
  for (const CompareMean& m : means) {
    if (m.scope == "mean") {
      all_of[m.pipeline] = m.recordings;
    } else if (m.recordings == all_of[m.pipeline]) {
      same_as_mean[m.scope].push_back(m.pipeline);
      continue;  // would repeat the mean row
    }
    const bool mag = magnetometer_of(runs, m.pipeline);
    out += "| " + m.pipeline + " | " + m.scope + " | " + std::to_string(m.runs) + " |";
    for (const std::size_t i : columns.shown) {
      out += " " + metric_cell(m.values[i], metrics[i].title, mag, options) + " |";
    }
    out += "\n";
  }
  if (!same_as_mean.empty()) {
    std::vector<std::string> names;
    names.reserve(same_as_mean.size());
    for (const auto& [g, p] : same_as_mean) names.push_back(g);
    out += "\nGroups holding every recording of a pipeline (their mean is its mean row): " +
           join(names) + ".\n";
  }

  bool failed = false;
  for (const CompareRun& r : runs) {
    if (r.ok) continue;
    if (!failed) out += "\n## Failed runs\n\n";
    failed = true;
    out += "- " + r.pipeline + " on " + r.recording + ": " + one_line(r.error) + "\n";
  }
  return out;
}

}  // namespace fusegraph::eval
