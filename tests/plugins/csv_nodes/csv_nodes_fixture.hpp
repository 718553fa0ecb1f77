// Shared fixture of the csv_source / csv_sink tests: statically linked plugins, a graph from a
// YAML string, a fresh temporary folder per test and the output file read back.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "fusegraph/graph.hpp"
#include "fusegraph/io/csv.hpp"
#include "fusegraph_test_support.hpp"

namespace fusegraph::csv_nodes_test {

namespace fs = std::filesystem;

inline Graph build(const std::string& yaml) { return test_support::build_graph(yaml); }
using test_support::report_count;

class CsvNodes : public ::testing::Test {
 protected:
  std::string file(const std::string& name, const std::string& content) const {
    return tmp_.write(name, content);
  }
  static std::string slurp(const std::string& p) { return test_support::read_file(p); }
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

  test_support::TempDir tmp_{"fusegraph_csv_nodes"};  // a fresh folder per test
  fs::path dir_ = tmp_.root();
  std::string out_ = (dir_ / "out" / "result.csv").string();
};

}  // namespace fusegraph::csv_nodes_test
