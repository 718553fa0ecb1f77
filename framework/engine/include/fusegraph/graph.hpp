// A pipeline: nodes from plugins, wired as in a YAML config, run one pass per sample.
//
//   plugin_path: [plugins]            # optional extra folders, relative to this file
//   nodes:
//     imu:  {type: csv_source, params: {path: walk.csv, outputs: {...}}}
//     gain: {type: gain, params: {k: 2.0}}
//     out:  {type: csv_sink, params: {path: out.csv, inputs: [y]}}
//   connections:
//     - imu.accel -> gain.in
//     - gain.out  -> out.y
//
// The builder rejects, naming the file and line: a duplicate node name, an unknown type, an
// unknown port, a type or dimension mismatch, an input left unconnected, two writers into one
// input, and a cycle (a non-feedthrough node such as `delay` is the one way to feed back).
//
// Scheduling (DESIGN "Time and scheduling"): nodes run in topological order (ties in file order)
// once per sample of the clock, which is the first source in the file; the run ends when the
// clock has no more samples. Port storage is allocated once, when the graph is built; a step
// allocates nothing.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "fusegraph/config_tree.hpp"
#include "fusegraph/export.hpp"
#include "fusegraph/registry.hpp"

namespace fusegraph {

struct GraphOptions {
  /// `node.param=value` (or `node.param.sub=value`); the value is parsed as YAML.
  std::vector<std::string> overrides;
  /// Use this registry (e.g. with statically linked plugins) instead of scanning the search path.
  /// It must outlive the graph's construction; nodes keep their libraries open themselves.
  Registry* registry = nullptr;
  /// Also scan the search path when `registry` is given.
  bool scan_plugins = true;
};

struct FUSEGRAPH_API RunSummary {
  std::int64_t samples = 0;
  double seconds = 0.0;
  struct NodeReport {
    std::string node;
    Report report;
  };
  std::vector<NodeReport> reports;
  std::string to_string() const;
};

class FUSEGRAPH_API Graph {
 public:
  static Graph from_file(const std::string& path, const GraphOptions& options = {});
  /// `name` labels errors; relative paths resolve against `base_dir`.
  static Graph from_yaml(const std::string& yaml, const std::string& name,
                         const std::string& base_dir, const GraphOptions& options = {});
  static Graph from_config(ConfigPtr root, const std::string& base_dir,
                           const GraphOptions& options = {});

  Graph(Graph&&) noexcept;
  Graph& operator=(Graph&&) noexcept;
  ~Graph();

  /// start(), every sample, finish(). `progress` (optional) is called now and then with the
  /// clock's progress in [0, 1] (negative when unknown). A graph with an offline node (a node
  /// whose passes() > 1, such as a smoother) replays its sources that many times; see node.hpp.
  RunSummary run(const std::function<void(double)>& progress = {});

  // Finer control (tests, benchmarks, embedding), for streaming graphs (passes() == 1).
  void start();
  /// One sample: false when the clock has no more.
  bool step();
  /// Passes over the recording that run() makes (known after start()).
  int passes() const;
  void finish();
  void reset();
  RunSummary summary() const;

  Node* node(std::string_view name) const;
  std::string node_type(std::string_view name) const;
  /// Node names in execution order.
  std::vector<std::string> order() const;
  /// A readable description: nodes in order with their ports, and the connections.
  std::string describe() const;
  /// Graphviz dot.
  std::string dot() const;

  /// Implementation detail (framework/engine/src/graph_impl.hpp).
  struct Impl;

 private:
  friend class Pipeline;  // fusegraph/pipeline.hpp: binds host inputs and outputs to the ports
  explicit Graph(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Applies `node.param=value` overrides to a parsed config (used by Graph and by tools that
/// rewrite configs, such as `fusegraph evaluate`).
FUSEGRAPH_API void apply_overrides(const ConfigPtr& root,
                                   const std::vector<std::string>& overrides);

}  // namespace fusegraph
