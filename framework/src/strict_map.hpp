// Internal: strict typed reading of a ConfigNode map for the fixed-format files (calibration,
// noise). Every error is a ConfigError at the offending node's line; finish() rejects keys that
// were not read, so a typo never passes silently.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "fusegraph/config_tree.hpp"

namespace fusegraph::detail {

class StrictMap {
 public:
  /// `scope` is the dotted key path of this map ("accelerometer.channels[1]"), "" for the root.
  StrictMap(ConfigPtr node, std::string scope);

  bool has(std::string_view key) const;
  double number(std::string_view key) const;
  std::optional<double> optional_number(std::string_view key) const;
  long integer(std::string_view key) const;
  bool boolean(std::string_view key, bool def) const;
  std::string text(std::string_view key) const;
  std::string optional_text(std::string_view key) const;
  std::vector<std::string> texts(std::string_view key) const;  // absent: empty
  std::optional<Eigen::Matrix3d> matrix3(std::string_view key) const;
  /// A nested map (required).
  StrictMap child(std::string_view key) const;
  /// A required list; each item is returned with its scope "key[i]".
  std::vector<std::pair<ConfigPtr, std::string>> list(std::string_view key) const;

  /// Marks an optional key as known (read elsewhere, or absent).
  void allow(std::string_view key) const { used_.insert(std::string(key)); }
  [[noreturn]] void fail(std::string_view key, const std::string& message) const;
  /// Throws on the first key no getter read.
  void finish() const;
  const Location& where() const { return node_->where; }
  std::string key_path(std::string_view key) const;

 private:
  ConfigPtr require(std::string_view key) const;
  ConfigPtr node_;
  std::string scope_;
  mutable std::set<std::string, std::less<>> used_;
};

/// A finite number from a scalar node; throws ConfigError otherwise.
double scalar_number(const ConfigNode& node, const std::string& key);

/// YAML double-quoted string with escapes.
std::string yaml_quote(const std::string& s);
/// A number with round-trip precision ("%.17g", shortest form that reads back exactly).
std::string yaml_number(double v);

}  // namespace fusegraph::detail
