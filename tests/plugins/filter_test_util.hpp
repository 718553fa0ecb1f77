// Helpers for the filter plugin tests (kalman_filter, extended_kalman_filter): a temporary
// folder, CSV files in and out, and graphs built from YAML with statically linked plugins, run
// and their sink read back.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "fusegraph/graph.hpp"
#include "fusegraph_test_support.hpp"

namespace fusegraph::math_test {

using test_support::build_graph;
using test_support::report_count;

/// A CSV table read back: column name → values (empty cell → NaN).
struct Table {
  std::vector<std::string> header;
  std::map<std::string, std::vector<double>> columns;
  size_t rows() const { return columns.empty() ? 0 : columns.begin()->second.size(); }
  const std::vector<double>& at(const std::string& name) const {
    auto it = columns.find(name);
    if (it == columns.end()) throw std::runtime_error("no column " + name);
    return it->second;
  }
};

inline std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream ss(line);
  while (std::getline(ss, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

inline Table read_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  Table t;
  std::string line;
  std::getline(in, line);
  t.header = split_csv_line(line);
  for (const auto& h : t.header) t.columns[h];
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const auto cells = split_csv_line(line);
    for (size_t i = 0; i < t.header.size(); ++i) {
      const std::string c = i < cells.size() ? cells[i] : "";
      t.columns[t.header[i]].push_back(c.empty() ? std::nan("") : std::stod(c));
    }
  }
  return t;
}

/// The YAML line of a csv_source `imu` reading `file` with vector3 outputs gyro (columns gx, gy,
/// gz) and accel (ax, ay, az), then `more_outputs` (", name: {type: ..., columns: [...]}").
inline std::string imu_source_yaml(const std::string& file, const std::string& more_outputs = "") {
  return "  imu: {type: csv_source, params: {path: " + file +
         ", outputs: {gyro: {type: vector3, columns: [gx, gy, gz]}, accel: {type: vector3, "
         "columns: [ax, ay, az]}" +
         more_outputs + "}}}\n";
}

/// The YAML line of the csv_sink `out` writing `inputs` ("state, covariance") to out.csv.
inline std::string out_csv_sink_yaml(const std::string& inputs) {
  return "  out: {type: csv_sink, params: {path: out.csv, inputs: [" + inputs + "]}}\n";
}

/// A fresh temporary folder per test, removed afterwards.
class TempDirTest : public ::testing::Test {
 protected:
  std::string file(const std::string& name, const std::string& content) const {
    return tmp_.write(name, content);
  }
  std::string path(const std::string& name) const { return tmp_.path(name); }
  /// Builds `yaml` in the folder, runs it and reads back its sink's out.csv; the run's summary
  /// in *summary if given.
  Table run_to_table(const std::string& yaml, RunSummary* summary = nullptr) const {
    Graph g = build_graph(yaml, dir_.string());
    const RunSummary s = g.run();
    if (summary) *summary = s;
    return read_csv(path("out.csv"));
  }
  test_support::TempDir tmp_{"fusegraph_math"};
  const std::filesystem::path dir_ = tmp_.root();
};

}  // namespace fusegraph::math_test
