// Helpers for the filter plugin tests (kalman_filter, extended_kalman_filter): a temporary
// folder, CSV files in and out, and graphs built from YAML with statically linked plugins.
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

/// A fresh temporary folder per test, removed afterwards.
class TempDirTest : public ::testing::Test {
 protected:
  std::string file(const std::string& name, const std::string& content) const {
    return tmp_.write(name, content);
  }
  std::string path(const std::string& name) const { return tmp_.path(name); }
  test_support::TempDir tmp_{"fusegraph_math"};
  const std::filesystem::path dir_ = tmp_.root();
};

}  // namespace fusegraph::math_test
