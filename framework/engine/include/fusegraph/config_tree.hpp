// A parsed configuration document: a tree of scalars, sequences and maps, each node remembering
// the file, line and column it came from, so that every configuration error can name them.
//
// YAML is parsed into this tree once (framework/engine/src/yaml_tree.cc); everything after that
// works on the tree, which keeps yaml-cpp out of the headers every plugin includes.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "fusegraph/export.hpp"

namespace fusegraph {

/// Where something came from: file, 1-based line and column (0 = unknown).
struct FUSEGRAPH_API Location {
  std::string file;
  int line = 0;
  int column = 0;
  std::string to_string() const;  // "file:line:column" (parts that are known)
};

/// A configuration error: "file:line: key: message". Thrown while a graph is built, never while
/// it runs.
class FUSEGRAPH_API ConfigError : public std::runtime_error {
 public:
  ConfigError(const Location& where, std::string key, const std::string& message);
  ~ConfigError() override;
  const Location& where() const { return where_; }
  const std::string& key() const { return key_; }

 private:
  Location where_;
  std::string key_;
};

/// One node of a configuration document.
struct FUSEGRAPH_API ConfigNode {
  enum class Kind { kNull, kScalar, kSequence, kMap };
  Kind kind = Kind::kNull;
  std::string scalar;                              // kScalar: the text as written
  bool quoted = false;                             // kScalar: written in quotes (so it is a string)
  std::vector<std::shared_ptr<ConfigNode>> items;  // kSequence
  std::vector<std::pair<std::string, std::shared_ptr<ConfigNode>>> map;  // kMap, in file order
  Location where;

  /// The value under `key` in a map, or nullptr.
  std::shared_ptr<ConfigNode> get(std::string_view key) const;
  /// Sets or replaces `key` in a map.
  void set(const std::string& key, std::shared_ptr<ConfigNode> value);
  const char* kind_name() const;
};
using ConfigPtr = std::shared_ptr<ConfigNode>;

/// Parses YAML text. `file` names it in errors. Throws ConfigError on a syntax error.
FUSEGRAPH_API ConfigPtr parse_yaml(const std::string& text, const std::string& file);
/// Reads and parses a YAML file. Throws ConfigError naming the file if it cannot be read.
FUSEGRAPH_API ConfigPtr load_yaml_file(const std::string& path);

}  // namespace fusegraph
