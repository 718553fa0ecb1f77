#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "fusegraph/eval/compare.hpp"

namespace fusegraph::eval {
namespace {

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char esc[8];
      std::snprintf(esc, sizeof esc, "\\u%04x", static_cast<unsigned>(c));
      out += esc;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

/// CSV cell: quoted when it holds a comma, quote or newline.
std::string csv_cell(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (const char c : s) out += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string one_line(std::string s) {
  for (char& c : s) c = (c == '\n' || c == '|') ? ' ' : c;
  return s;
}

std::int64_t scored(const TrialResult& r) { return r.counted - r.missing_estimate; }

const char* sensors(bool magnetometer) { return magnetometer ? "9D" : "6D"; }

/// Whether the pipeline's runs read a magnetometer (the flag of its first run).
bool pipeline_magnetometer(const std::vector<CompareRun>& runs, const std::string& pipeline) {
  for (const CompareRun& r : runs) {
    if (r.pipeline == pipeline) return r.magnetometer;
  }
  return false;
}

}  // namespace

std::string compare_number(double v, const char* format, const char* missing) {
  if (!std::isfinite(v)) return missing;
  char text[64];
  std::snprintf(text, sizeof text, format, v);
  return text;
}

const std::vector<CompareMetric>& compare_metrics() { return eval::metrics(); }

double compare_value(const CompareRun& r, std::size_t metric) {
  return r.values.empty() ? compare_metrics()[metric].value(r.result) : r.values[metric];
}

const CompareMetric& ranked_metric() { return compare_metrics().front(); }

bool heading_metric(const std::string& title) {
  return title == "head RMSE" || title == "total RMSE" || title == "yaw RMSE" || title == "yaw max";
}

std::vector<CompareMean> compare_means(const std::vector<CompareRun>& runs,
                                       const std::vector<std::string>& pipelines) {
  const auto& metrics = compare_metrics();
  auto mean_of = [&](const std::string& pipeline, const std::string& scope) {
    CompareMean m{pipeline, scope, 0, std::vector<double>(metrics.size(), 0.0), {}};
    std::vector<int> n(metrics.size(), 0);
    for (const CompareRun& r : runs) {
      if (!r.ok || r.pipeline != pipeline) continue;
      if (scope != "mean" && std::find(r.groups.begin(), r.groups.end(), scope) == r.groups.end())
        continue;
      ++m.runs;
      m.recordings.push_back(r.recording);
      for (std::size_t i = 0; i < metrics.size(); ++i) {
        const double v = compare_value(r, i);
        if (std::isfinite(v)) {
          m.values[i] += v;
          ++n[i];
        }
      }
    }
    for (std::size_t i = 0; i < metrics.size(); ++i) {
      m.values[i] = n[i] > 0 ? m.values[i] / n[i] : std::nan("");
    }
    return m;
  };
  std::vector<CompareMean> out;
  for (const std::string& p : pipelines) {
    out.push_back(mean_of(p, "mean"));
    std::map<std::string, int> groups;  // sorted group names of this pipeline's runs
    for (const CompareRun& r : runs) {
      if (r.ok && r.pipeline == p) {
        for (const std::string& g : r.groups) ++groups[g];
      }
    }
    for (const auto& [g, count] : groups) {
      if (count > 1) out.push_back(mean_of(p, g));
    }
  }
  return out;
}

std::vector<CompareRank> compare_ranking(const std::vector<CompareRun>& runs,
                                         const std::vector<std::string>& pipelines) {
  // recording -> pipeline -> value, finite values of successful runs only.
  std::map<std::string, std::map<std::string, double>> values;
  for (const CompareRun& r : runs) {
    if (!r.ok) continue;
    const double v = compare_value(r, 0);
    if (std::isfinite(v)) values[r.recording][r.pipeline] = v;
  }
  std::vector<CompareRank> out;
  for (const std::string& p : pipelines) {
    CompareRank rank{p, 0, 0.0, 0.0, 0, static_cast<int>(values.size())};
    for (const auto& [recording, by_pipeline] : values) {
      const auto it = by_pipeline.find(p);
      if (it == by_pipeline.end()) continue;
      ++rank.runs;
      rank.mean += it->second;
      double best = it->second;
      for (const auto& [other, v] : by_pipeline) best = std::min(best, v);
      if (it->second == best) ++rank.wins;
    }
    rank.mean = rank.runs > 0 ? rank.mean / rank.runs : std::nan("");
    out.push_back(rank);
  }
  auto tier = [](const CompareRank& r) {
    return r.runs == 0 ? 2 : (r.runs == r.contested ? 0 : 1);
  };
  std::stable_sort(out.begin(), out.end(), [&](const CompareRank& a, const CompareRank& b) {
    if (tier(a) != tier(b)) return tier(a) < tier(b);
    return tier(a) < 2 && a.mean < b.mean;
  });
  const double best = out.empty() ? std::nan("") : out.front().mean;
  for (CompareRank& r : out) r.to_best = r.mean - best;
  return out;
}

std::string compare_ranking_table(const std::vector<CompareRank>& ranking) {
  std::string out = std::string("| rank | pipeline | ") + ranked_metric().title +
                    " | Δ to best | wins | recordings |\n|---:|---|---:|---:|---:|---:|\n";
  for (std::size_t k = 0; k < ranking.size(); ++k) {
    const CompareRank& r = ranking[k];
    const std::string delta =
        k == 0 ? std::string("best") : compare_number(r.to_best, "%+.3f", "–");
    out += "| " + std::to_string(k + 1) + " | " + r.pipeline + " | " +
           compare_number(r.mean, "%.3f", "–") + " | " + delta + " | " + std::to_string(r.wins) +
           " of " + std::to_string(r.contested) + " | " + std::to_string(r.runs) + " |\n";
  }
  return out;
}

std::string compare_csv(const std::vector<CompareRun>& runs,
                        const std::vector<CompareMean>& means) {
  const auto& metrics = compare_metrics();
  std::string out = "pipeline,recording,status,samples,missing_estimate,unmatched_rows";
  for (const CompareMetric& m : metrics) out += std::string(",") + m.title;
  out += ",config,estimate,truth,seconds,error,sensors\n";
  for (const CompareRun& r : runs) {
    out += csv_cell(r.pipeline) + "," + csv_cell(r.recording) + "," + (r.ok ? "ok" : "failed");
    if (r.ok) {
      out += "," + std::to_string(scored(r.result)) + "," +
             std::to_string(r.result.missing_estimate) + "," +
             std::to_string(r.result.unmatched_rows);
    } else {
      out += ",,,";
    }
    for (std::size_t i = 0; i < metrics.size(); ++i) {
      out += "," + (r.ok ? compare_number(compare_value(r, i), "%.9g", "") : std::string());
    }
    out += "," + csv_cell(r.config) + "," + csv_cell(r.ok ? r.estimate_path : "") + "," +
           csv_cell(r.truth_path) + "," + compare_number(r.seconds, "%.3f", "") + "," +
           csv_cell(one_line(r.error)) + "," + sensors(r.magnetometer) + "\n";
  }
  for (const CompareMean& m : means) {
    out += csv_cell(m.pipeline) + "," + csv_cell(m.scope == "mean" ? "mean" : "group:" + m.scope) +
           "," + (m.scope == "mean" ? "mean" : "group") + "," + std::to_string(m.runs) + ",,";
    for (const double v : m.values) out += "," + compare_number(v, "%.9g", "");
    out += std::string(",,,,,,") + sensors(pipeline_magnetometer(runs, m.pipeline)) + "\n";
  }
  return out;
}

std::string compare_json(const std::vector<CompareRun>& runs, const std::vector<CompareMean>& means,
                         const std::vector<CompareRank>& ranking) {
  const auto& metrics = compare_metrics();
  std::string out = "{\n  \"runs\": [";
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const CompareRun& r = runs[k];
    out += std::string(k ? "," : "") + "\n    {\"pipeline\": " + json_string(r.pipeline) +
           ", \"recording\": " + json_string(r.recording) +
           ", \"config\": " + json_string(r.config) + ", \"sensors\": \"" +
           sensors(r.magnetometer) + "\", \"status\": " + (r.ok ? "\"ok\"" : "\"failed\"");
    if (r.ok) {
      out += ", \"samples\": " + std::to_string(scored(r.result)) +
             ", \"missing_estimate\": " + std::to_string(r.result.missing_estimate) +
             ", \"unmatched_rows\": " + std::to_string(r.result.unmatched_rows) +
             ", \"estimate\": " + json_string(r.estimate_path) + ", \"metrics\": {";
      for (std::size_t i = 0; i < metrics.size(); ++i) {
        out += std::string(i ? ", " : "") + json_string(metrics[i].title) + ": " +
               compare_number(compare_value(r, i), "%.9g", "null");
      }
      out += "}";
    } else {
      out += ", \"error\": " + json_string(r.error);
    }
    out += ", \"truth\": " + json_string(r.truth_path) +
           ", \"seconds\": " + compare_number(r.seconds, "%.3f", "null") + "}";
  }
  out += "\n  ],\n  \"means\": [";
  for (std::size_t k = 0; k < means.size(); ++k) {
    const CompareMean& m = means[k];
    out += std::string(k ? "," : "") + "\n    {\"pipeline\": " + json_string(m.pipeline) +
           ", \"over\": " + json_string(m.scope) + ", \"runs\": " + std::to_string(m.runs) +
           ", \"metrics\": {";
    for (std::size_t i = 0; i < metrics.size(); ++i) {
      out += std::string(i ? ", " : "") + json_string(metrics[i].title) + ": " +
             compare_number(m.values[i], "%.9g", "null");
    }
    out += "}}";
  }
  out += "\n  ],\n  \"ranking\": {\"metric\": " + json_string(ranked_metric().title) +
         ", \"pipelines\": [";
  for (std::size_t k = 0; k < ranking.size(); ++k) {
    const CompareRank& r = ranking[k];
    out += std::string(k ? "," : "") + "\n    {\"rank\": " + std::to_string(k + 1) +
           ", \"pipeline\": " + json_string(r.pipeline) +
           ", \"mean\": " + compare_number(r.mean, "%.9g", "null") +
           ", \"to_best\": " + compare_number(r.to_best, "%.9g", "null") +
           ", \"wins\": " + std::to_string(r.wins) + ", \"recordings\": " + std::to_string(r.runs) +
           ", \"contested\": " + std::to_string(r.contested) + "}";
  }
  return out + "\n  ]}\n}\n";
}

}  // namespace fusegraph::eval
