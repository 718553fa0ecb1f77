#include "compare_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace fusegraph::eval {
namespace {

std::string number(double v, const char* format, const char* missing) {
  if (!std::isfinite(v)) return missing;
  char text[64];
  std::snprintf(text, sizeof text, format, v);
  return text;
}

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

}  // namespace

const std::vector<CompareMetric>& compare_metrics() { return eval::metrics(); }

std::vector<CompareMean> compare_means(const std::vector<CompareRun>& runs,
                                       const std::vector<std::string>& pipelines) {
  const auto& metrics = compare_metrics();
  auto mean_of = [&](const std::string& pipeline, const std::string& scope) {
    CompareMean m{pipeline, scope, 0, std::vector<double>(metrics.size(), 0.0)};
    std::vector<int> n(metrics.size(), 0);
    for (const CompareRun& r : runs) {
      if (!r.ok || r.pipeline != pipeline) continue;
      if (scope != "mean" && std::find(r.groups.begin(), r.groups.end(), scope) == r.groups.end())
        continue;
      ++m.runs;
      for (std::size_t i = 0; i < metrics.size(); ++i) {
        const double v = metrics[i].value(r.result);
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
    for (const auto& [g, count] : groups) out.push_back(mean_of(p, g));
  }
  return out;
}

std::string compare_markdown(const std::vector<CompareRun>& runs,
                             const std::vector<CompareMean>& means) {
  const auto& metrics = compare_metrics();
  std::string header, rule;
  for (const CompareMetric& m : metrics) {
    header += std::string(" ") + m.title + " |";
    rule += "---:|";
  }
  std::string out = "## Runs (angles in degrees)\n\n| pipeline | recording | status | samples |" +
                    header + "\n|---|---|---|---:|" + rule + "\n";
  for (const CompareRun& r : runs) {
    out += "| " + r.pipeline + " | " + r.recording + " | " + (r.ok ? "ok" : "FAILED") + " | " +
           (r.ok ? std::to_string(scored(r.result)) : "") + " |";
    for (const CompareMetric& m : metrics) {
      out += " " + (r.ok ? number(m.value(r.result), "%.3f", "–") : std::string("–")) + " |";
    }
    out += "\n";
  }
  out +=
      "\n## Means per pipeline (over recordings; per BROAD group where trials.json exists)\n\n"
      "| pipeline | over | runs |" +
      header + "\n|---|---|---:|" + rule + "\n";
  for (const CompareMean& m : means) {
    out += "| " + m.pipeline + " | " + m.scope + " | " + std::to_string(m.runs) + " |";
    for (const double v : m.values) out += " " + number(v, "%.3f", "–") + " |";
    out += "\n";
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

std::string compare_csv(const std::vector<CompareRun>& runs,
                        const std::vector<CompareMean>& means) {
  const auto& metrics = compare_metrics();
  std::string out = "pipeline,recording,status,samples,missing_estimate,unmatched_rows";
  for (const CompareMetric& m : metrics) out += std::string(",") + m.title;
  out += ",config,estimate,truth,seconds,error\n";
  for (const CompareRun& r : runs) {
    out += csv_cell(r.pipeline) + "," + csv_cell(r.recording) + "," + (r.ok ? "ok" : "failed");
    if (r.ok) {
      out += "," + std::to_string(scored(r.result)) + "," +
             std::to_string(r.result.missing_estimate) + "," +
             std::to_string(r.result.unmatched_rows);
    } else {
      out += ",,,";
    }
    for (const CompareMetric& m : metrics) {
      out += "," + (r.ok ? number(m.value(r.result), "%.9g", "") : std::string());
    }
    out += "," + csv_cell(r.config) + "," + csv_cell(r.ok ? r.estimate_path : "") + "," +
           csv_cell(r.truth_path) + "," + number(r.seconds, "%.3f", "") + "," +
           csv_cell(one_line(r.error)) + "\n";
  }
  for (const CompareMean& m : means) {
    out += csv_cell(m.pipeline) + "," + csv_cell(m.scope == "mean" ? "mean" : "group:" + m.scope) +
           "," + (m.scope == "mean" ? "mean" : "group") + "," + std::to_string(m.runs) + ",,";
    for (const double v : m.values) out += "," + number(v, "%.9g", "");
    out += ",,,,,\n";
  }
  return out;
}

std::string compare_json(const std::vector<CompareRun>& runs,
                         const std::vector<CompareMean>& means) {
  const auto& metrics = compare_metrics();
  std::string out = "{\n  \"runs\": [";
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const CompareRun& r = runs[k];
    out += std::string(k ? "," : "") + "\n    {\"pipeline\": " + json_string(r.pipeline) +
           ", \"recording\": " + json_string(r.recording) +
           ", \"config\": " + json_string(r.config) +
           ", \"status\": " + (r.ok ? "\"ok\"" : "\"failed\"");
    if (r.ok) {
      out += ", \"samples\": " + std::to_string(scored(r.result)) +
             ", \"missing_estimate\": " + std::to_string(r.result.missing_estimate) +
             ", \"unmatched_rows\": " + std::to_string(r.result.unmatched_rows) +
             ", \"estimate\": " + json_string(r.estimate_path) + ", \"metrics\": {";
      for (std::size_t i = 0; i < metrics.size(); ++i) {
        out += std::string(i ? ", " : "") + json_string(metrics[i].title) + ": " +
               number(metrics[i].value(r.result), "%.9g", "null");
      }
      out += "}";
    } else {
      out += ", \"error\": " + json_string(r.error);
    }
    out += ", \"truth\": " + json_string(r.truth_path) +
           ", \"seconds\": " + number(r.seconds, "%.3f", "null") + "}";
  }
  out += "\n  ],\n  \"means\": [";
  for (std::size_t k = 0; k < means.size(); ++k) {
    const CompareMean& m = means[k];
    out += std::string(k ? "," : "") + "\n    {\"pipeline\": " + json_string(m.pipeline) +
           ", \"over\": " + json_string(m.scope) + ", \"runs\": " + std::to_string(m.runs) +
           ", \"metrics\": {";
    for (std::size_t i = 0; i < metrics.size(); ++i) {
      out += std::string(i ? ", " : "") + json_string(metrics[i].title) + ": " +
             number(m.values[i], "%.9g", "null");
    }
    out += "}}";
  }
  return out + "\n  ]\n}\n";
}

std::string compare_summary(const std::vector<CompareMean>& means) {
  static const char* const kShown[] = {"incl RMSE", "total RMSE", "roll RMSE",  "pitch RMSE",
                                       "yaw RMSE",  "QRI prec",   "QRI recall", "mean NIS"};
  const auto& metrics = compare_metrics();
  std::string out = "| pipeline | runs |";
  std::string rule = "|---|---:|";
  for (const char* s : kShown) {
    out += std::string(" ") + s + " |";
    rule += "---:|";
  }
  out += "\n" + rule + "\n";
  for (const CompareMean& m : means) {
    if (m.scope != "mean") continue;
    out += "| " + m.pipeline + " | " + std::to_string(m.runs) + " |";
    for (const char* s : kShown) {
      for (std::size_t i = 0; i < metrics.size(); ++i) {
        if (std::string(metrics[i].title) == s)
          out += " " + number(m.values[i], "%.3f", "–") + " |";
      }
    }
    out += "\n";
  }
  return out;
}

}  // namespace fusegraph::eval
