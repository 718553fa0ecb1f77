// Shared fixture of the csv_source / csv_sink tests: statically linked plugins, a graph from a
// YAML string, a fresh temporary folder per test and the output file read back.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <string>
#include <string_view>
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
  /// "nodes:" and the first lines of a block-style csv_source `src` reading `path` (lines 1-5;
  /// the source's further params follow at six spaces).
  static std::string source_head(const std::string& path) {
    return "nodes:\n  src:\n    type: csv_source\n    params:\n      path: " + path + "\n";
  }
  /// The YAML after the source nodes: the csv_sink `out` writing out_ (with `extra_params`
  /// after its inputs) and a connection from each "node.port" of `sources` to out.port.
  std::string sink_of(std::initializer_list<std::string_view> sources,
                      std::string_view extra_params = "") const {
    std::string inputs, connections;
    for (const std::string_view source : sources) {
      const std::string_view port = source.substr(source.find('.') + 1);
      inputs += (inputs.empty() ? "" : ", ") + std::string(port);
      connections += "  - " + std::string(source) + " -> out." + std::string(port) + "\n";
    }
    return "  out: {type: csv_sink, params: {path: " + out_ + ", inputs: [" + inputs + "]" +
           std::string(extra_params) + "}}\nconnections:\n" + connections;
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

  test_support::TempDir tmp_{"fusegraph_csv_nodes"};  // a fresh folder per test
  fs::path dir_ = tmp_.root();
  std::string out_ = (dir_ / "out" / "result.csv").string();
};

}  // namespace fusegraph::csv_nodes_test
