// The attitude nodes through a Graph built from YAML (plugins linked statically): a CSV log
// written to a temporary folder, read by csv_source, the node, and a csv_sink whose file is read
// back (as tests/plugins/hybrid_filter/hybrid_plugins_test.cc does).
#pragma once

#include <cmath>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "attitude_sim.hpp"
#include "fusegraph/graph.hpp"
#include "fusegraph/io/csv.hpp"
#include "fusegraph_test_support.hpp"

namespace fusegraph::attitude_test {

/// t,gx,gy,gz,ax,ay,az with `stamps` (one per sample; empty: the samples' own t); a sample
/// without accelerometer writes empty accel cells, a NaN writes "NaN".
inline std::string write_log(const test_support::TempDir& dir, const std::vector<ImuSample>& data,
                             const std::vector<double>& stamps = {}) {
  std::string path = dir.path("log.csv");
  std::ofstream f(path);
  f.precision(17);
  f << "t,gx,gy,gz,ax,ay,az\n";
  auto cell = [&](double v) -> std::ofstream& {
    if (std::isnan(v)) {
      f << "NaN";
    } else {
      f << v;
    }
    return f;
  };
  for (std::size_t k = 0; k < data.size(); ++k) {
    const ImuSample& s = data[k];
    f << (stamps.empty() ? s.t : stamps[k]);
    for (int i = 0; i < 3; ++i) {
      f << ',';
      cell(s.gyro(i));
    }
    for (int i = 0; i < 3; ++i) {
      f << ',';
      if (s.has_accel) cell(s.accel(i));
    }
    f << '\n';
  }
  return path;
}

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  /// Index of the first column whose name starts with `prefix`.
  int column(const std::string& prefix) const {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i].rfind(prefix, 0) == 0) return static_cast<int>(i);
    }
    return -1;
  }
};

inline CsvTable read_table(const std::string& path) {
  CsvReadOptions opt;
  opt.allow_empty = true;
  CsvReader r(path, opt);
  CsvTable t;
  t.header = r.header();
  while (r.next()) t.rows.emplace_back(r.values().begin(), r.values().end());
  return t;
}

/// YAML of csv_source `imu` (path LOG) → node `att` of `type` with flow-map `params` →
/// csv_sink `out` (path OUT) writing `outputs` of the node.
inline std::string pipeline_yaml(const std::string& source, const std::string& type,
                                 const std::string& params,
                                 const std::vector<std::string>& outputs) {
  std::string y = "nodes:\n" + source + "  att: {type: " + type;
  if (!params.empty()) y += ", params: {" + params + "}";
  y += "}\n  out: {type: csv_sink, params: {path: OUT, inputs: [";
  for (std::size_t i = 0; i < outputs.size(); ++i) y += (i ? ", " : "") + outputs[i];
  y += "]}}\nconnections:\n  - imu.gyro -> att.gyro\n  - imu.accel -> att.accel\n";
  for (const std::string& o : outputs) y += "  - att." + o + " -> out." + o + "\n";
  return y;
}

/// The csv_source `imu` reading LOG (gyro and accel from gx..gz, ax..az).
inline std::string csv_source_yaml() { return test_support::imu_csv_source_yaml("LOG"); }

using test_support::replace_all;

/// Runs the pipeline; returns the sink's table and (optionally) the run summary.
inline CsvTable run_pipeline(const test_support::TempDir& dir, const std::string& yaml,
                             const std::string& log, RunSummary* summary = nullptr) {
  const std::string out = dir.path("out.csv");
  Graph g = test_support::build_graph(replace_all(replace_all(yaml, "LOG", log), "OUT", out),
                                      dir.root().string());
  const RunSummary s = g.run();
  if (summary) *summary = s;
  return read_table(out);
}

/// The quaternion (w, x, y, z columns from `col`) of a row; NaN components stay NaN.
inline Eigen::Quaterniond row_quaternion(const std::vector<double>& row, int col) {
  return Eigen::Quaterniond(row[col], row[col + 1], row[col + 2], row[col + 3]);
}

}  // namespace fusegraph::attitude_test
