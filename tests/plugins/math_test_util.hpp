// Helpers for the filter plugin tests (kalman_filter, extended_kalman_filter): a temporary
// folder, CSV files in and out, and graphs built from YAML with statically linked plugins.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "fusegraph/graph.hpp"
#include "fusegraph/plugin.hpp"
#include "fusegraph/registry.hpp"

namespace fusegraph::math_test {

inline Registry& static_registry() {
  static Registry reg = [] {
    Registry r;
    r.add_static(detail::local_manifest());
    return r;
  }();
  return reg;
}

inline Graph build_graph(const std::string& yaml, const std::string& base_dir) {
  GraphOptions o;
  o.registry = &static_registry();
  o.scan_plugins = false;
  return Graph::from_yaml(yaml, "test.yaml", base_dir, o);
}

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
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() /
           ("fusegraph_math_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" +
            info->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string file(const std::string& name, const std::string& content) const {
    const auto path = dir_ / name;
    std::ofstream(path) << content;
    return path.string();
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::filesystem::path dir_;
};

/// Count reported by `node` under `line`, or −1.
inline std::int64_t report_count(const RunSummary& s, const std::string& node,
                                 const std::string& line) {
  for (const auto& r : s.reports) {
    if (r.node != node) continue;
    for (const auto& l : r.report.lines())
      if (l.name == line) return l.count;
  }
  return -1;
}

}  // namespace fusegraph::math_test
