// Shared fixture of the csv_source / csv_sink tests: statically linked plugins, a graph from a
// YAML string, a fresh temporary folder per test and the output file read back.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "fusegraph/csv.hpp"
#include "fusegraph/graph.hpp"

namespace fusegraph::csv_nodes_test {

namespace fs = std::filesystem;

inline Registry& static_registry() {
  static Registry reg = [] {
    Registry r;
    r.add_static(detail::local_manifest());
    return r;
  }();
  return reg;
}

inline Graph build(const std::string& yaml) {
  GraphOptions o;
  o.registry = &static_registry();
  o.scan_plugins = false;
  return Graph::from_yaml(yaml, "test.yaml", ".", o);
}

inline std::int64_t report_count(const RunSummary& s, const std::string& node,
                                 const std::string& line) {
  for (const auto& r : s.reports) {
    if (r.node != node) continue;
    for (const auto& l : r.report.lines()) {
      if (l.name == line) return l.count;
    }
  }
  return -1;
}

class CsvNodes : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("fusegraph_csv_nodes_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    out_ = (dir_ / "out" / "result.csv").string();
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string file(const std::string& name, const std::string& content) const {
    const std::string p = (dir_ / name).string();
    std::ofstream(p, std::ios::binary) << content;
    return p;
  }
  static std::string slurp(const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  /// Header and rows of the output file.
  std::vector<std::vector<double>> output(std::vector<std::string>* header = nullptr) const {
    CsvReadOptions opt;
    opt.allow_empty = true;
    CsvReader r(out_, opt);
    if (header) *header = r.header();
    std::vector<std::vector<double>> rows;
    while (r.next()) rows.emplace_back(r.values().begin(), r.values().end());
    return rows;
  }

  fs::path dir_;
  std::string out_;
};

}  // namespace fusegraph::csv_nodes_test
