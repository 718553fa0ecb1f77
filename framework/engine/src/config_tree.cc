#include "fusegraph/config_tree.hpp"

namespace fusegraph {

std::string Location::to_string() const {
  std::string s = file.empty() ? std::string("<config>") : file;
  if (line > 0) {
    s += ":" + std::to_string(line);
    if (column > 0) s += ":" + std::to_string(column);
  }
  return s;
}

namespace {
std::string format_error(const Location& where, const std::string& key, const std::string& msg) {
  std::string s = where.to_string() + ": ";
  if (!key.empty()) s += key + ": ";
  return s + msg;
}
}  // namespace

ConfigError::ConfigError(const Location& where, std::string key, const std::string& message)
    : std::runtime_error(format_error(where, key, message)), where_(where), key_(std::move(key)) {}

ConfigError::~ConfigError() = default;

std::shared_ptr<ConfigNode> ConfigNode::get(std::string_view key) const {
  if (kind != Kind::kMap) return nullptr;
  for (const auto& [k, v] : map) {
    if (k == key) return v;
  }
  return nullptr;
}

void ConfigNode::set(const std::string& key, std::shared_ptr<ConfigNode> value) {
  if (kind == Kind::kNull) kind = Kind::kMap;
  for (auto& [k, v] : map) {
    if (k == key) {
      v = std::move(value);
      return;
    }
  }
  map.emplace_back(key, std::move(value));
}

const char* ConfigNode::kind_name() const {
  switch (kind) {
    case Kind::kNull:
      return "nothing";
    case Kind::kScalar:
      return "a scalar";
    case Kind::kSequence:
      return "a list";
    case Kind::kMap:
      return "a map";
  }
  return "?";
}

}  // namespace fusegraph
