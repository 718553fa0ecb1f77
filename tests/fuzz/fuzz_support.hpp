// What every fuzz harness of tests/fuzz shares: a sandbox folder with small input fixtures, the
// rule that keeps a fuzzed config's files inside it, and a node that turns "a valid output holds
// a non-finite value" into a crash (DESIGN: filters never emit NaN), so that the fuzzer finds
// silent garbage as well as memory errors.
//
// The sandbox, made once per process under $TMPDIR and removed at exit:
//
//   <root>/a/b/c/          the config folder: configs' relative paths resolve from here, so the
//                          shipped configs (../out/demo/walk.csv, ../../../shared/data/broad/...)
//                          find a fixture and their outputs land inside <root>
//   <root>/a/b/out/demo/walk.csv, <root>/a/out/demo/walk.csv, <root>/a/out/sim/*.csv,
//   <root>/shared/data/broad/16_undisturbed_fast_translation_B.csv.gz,
//   <root>/a/b/c/imu.csv   the same 4 s IMU log (1.5 s at rest, then a roll oscillation at
//                          100 Hz) with every column name a shipped config reads
//
// A config whose scalars could name a file outside <root> (an absolute path, "~", "-" for stdin,
// or more ".." than the folder is deep) is not run. The process works in <config_dir>, so that
// paths given as overrides (relative to the current folder) stay inside as well; a libFuzzer
// run therefore needs absolute corpus and artifact paths: the fuzzer must not read the machine's
// files, block on stdin or write outside the sandbox.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fusegraph/config_tree.hpp"
#include "fusegraph/graph.hpp"
#include "fusegraph/registry.hpp"

namespace fusegraph::fuzz {

class Sandbox {
 public:
  /// The process's sandbox, made (with its fixtures) on first use.
  static Sandbox& instance();

  const std::string& root() const { return root_; }
  const std::string& config_dir() const { return config_dir_; }
  /// The build tree's plugins plus the harness's own `fuzz_finite_check` node.
  Registry& registry() { return registry_; }
  GraphOptions graph_options(std::vector<std::string> overrides = {});

  /// True when no scalar of the tree (keys included) can name a file outside the sandbox.
  bool confined(const ConfigPtr& root) const;
  /// The same rule for one string.
  static bool confined_path(const std::string& text);

  /// Removes what the last input wrote and rewrites the fixtures it changed, so that every input
  /// starts from the same files (a crash must replay from its input alone).
  void restore();

  /// Adds a fixture at <config_dir>/<relative> (kept by restore()).
  void add_fixture(const std::string& relative, std::string content);

  /// Writes `bytes` to <config_dir>/<name> (for the file-reading harnesses).
  std::string write_input(const std::string& name, const std::uint8_t* data, std::size_t size);

 private:
  Sandbox();
  ~Sandbox();
  struct Fixture {
    std::string path;
    std::string content;  // the CSV text
    std::string bytes;    // as written (compressed for .gz)
  };
  void write_fixture(Fixture& f) const;

  std::string root_;
  std::string config_dir_;
  std::vector<Fixture> fixtures_;
  Registry registry_;
};

/// The IMU fixture as CSV text: t, gx gy gz (rad/s), ax ay az (m/s²), temp, the seed layout's
/// raw channels (V) and BROAD's extra columns.
std::string imu_fixture_csv();

/// Adds a `fuzz_finite_check` node to a graph config and connects to it every output that a
/// `connections` entry reads, so each one is checked after every step. A tree without a usable
/// `nodes` map or `connections` list is left as it is (the builder will reject it).
void add_finite_checks(const ConfigPtr& root);

/// With FUSEGRAPH_FUZZ_VERBOSE set, prints `what` on stderr (how a seed fared, while writing one).
void verbose(const char* what);

/// Builds the graph and runs it (step by step, checked, for a streaming graph; run() for an
/// offline one). A std::exception from building or running is a rejected input, not a finding.
void build_and_run(const ConfigPtr& root, const std::vector<std::string>& overrides = {});

}  // namespace fusegraph::fuzz
