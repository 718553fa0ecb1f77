// Scaffolding shared by the tests and the benchmarks (target fusegraph_test_support):
//  - graphs built from YAML with the nodes linked into this executable (plugins' *_objects,
//    test nodes) and no plugin-folder scan;
//  - a fresh temporary folder per test or benchmark, removed afterwards;
//  - the count a node reported under a line of its run report;
//  - YAML text: placeholders replaced, a csv_source `imu` with vector3 outputs `gyro` and `accel`;
//  - the YAML of the seed's hybrid pipeline (ALGORITHM §5: gravity_monitor → adaptive_window →
//    hybrid_filter), fed by a source node named `imu` with vector3 outputs `gyro` and `accel`.
// Benchmarks of whole graphs: fusegraph_bench_support.hpp.
#pragma once

#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

#include "fusegraph/graph.hpp"
#include "fusegraph/registry.hpp"

namespace fusegraph::test_support {

/// The registry of the nodes linked statically into this executable (made once).
Registry& static_registry();

/// Options that build from static_registry() only; `overrides` as `--set key=value`.
GraphOptions static_graph_options(std::vector<std::string> overrides = {});

/// A graph from YAML text with static_graph_options(); errors name `file_name`.
Graph build_graph(const std::string& yaml, const std::string& base_dir = ".",
                  std::vector<std::string> overrides = {},
                  const std::string& file_name = "test.yaml");

/// The count `node` reported under `line` in a run summary, or −1 if there is no such line.
std::int64_t report_count(const RunSummary& summary, const std::string& node,
                          const std::string& line);

/// `s` with every `what` replaced by `with` (a YAML template's LOG, OUT placeholders).
std::string replace_all(std::string s, const std::string& what, const std::string& with);

/// YAML lines of a csv_source node `imu` reading `path` (a placeholder such as LOG, or a file)
/// with vector3 outputs `gyro` (columns gx, gy, gz) and `accel` (ax, ay, az).
std::string imu_csv_source_yaml(const std::string& path = "LOG");

/// The items of a YAML `connections:` block, "  - <edge>\n" per edge ("node.output -> node.input").
std::string connection_lines(std::initializer_list<std::string_view> edges);

/// A fresh empty folder below the system temp folder, named `<prefix>_<pid>_<n>`, removed with
/// everything in it when the object goes (a fixture member gives one folder per test).
class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "fusegraph_test");
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& root() const { return dir_; }
  /// `name` inside the folder (not created).
  std::string path(const std::string& name) const;
  /// Writes `content` to `name` inside the folder; returns its path.
  std::string write(const std::string& name, const std::string& content) const;

 private:
  std::filesystem::path dir_;
};

/// The whole content of a file (binary), or "" if it cannot be opened.
std::string read_file(const std::string& path);

/// The seed's hybrid pipeline as YAML lines: nodes `monitor` (gravity_monitor), `window`
/// (adaptive_window, unless `with_window` is false) and `hybrid` (hybrid_filter), each with the
/// given flow-map params text ("N: 100"; empty: defaults), and the connections from `imu`.
struct HybridPipelineYaml {
  std::string monitor_params;
  std::string window_params;
  std::string hybrid_params;
  bool with_window = true;

  /// "  monitor: {type: gravity_monitor, ...}\n  window: ...\n  hybrid: ...\n"
  std::string nodes() const;
  /// "  - imu.accel -> monitor.accel\n  ..." (F1 → F3 and the estimator's inputs).
  std::string connections() const;
};

}  // namespace fusegraph::test_support
