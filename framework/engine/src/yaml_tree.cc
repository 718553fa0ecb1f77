// YAML → ConfigNode, the only place that includes yaml-cpp.
#include <yaml-cpp/yaml.h>

#include <fstream>
#include <sstream>

#include "fusegraph/config_tree.hpp"

namespace fusegraph {
namespace {

ConfigPtr convert(const YAML::Node& y, const std::string& file) {
  auto node = std::make_shared<ConfigNode>();
  const YAML::Mark mark = y.Mark();
  node->where = {file, mark.line >= 0 ? mark.line + 1 : 0, mark.column >= 0 ? mark.column + 1 : 0};
  switch (y.Type()) {
    case YAML::NodeType::Scalar:
      node->kind = ConfigNode::Kind::kScalar;
      node->scalar = y.Scalar();
      node->quoted = y.Tag() == "!";
      break;
    case YAML::NodeType::Sequence:
      node->kind = ConfigNode::Kind::kSequence;
      for (const auto& item : y) node->items.push_back(convert(item, file));
      break;
    case YAML::NodeType::Map:
      node->kind = ConfigNode::Kind::kMap;
      for (const auto& kv : y) {
        const std::string key = kv.first.as<std::string>();
        if (node->get(key)) {
          const YAML::Mark km = kv.first.Mark();
          throw ConfigError({file, km.line + 1, km.column + 1}, key, "duplicate key");
        }
        node->map.emplace_back(key, convert(kv.second, file));
      }
      break;
    default:
      node->kind = ConfigNode::Kind::kNull;
  }
  return node;
}

}  // namespace

ConfigPtr parse_yaml(const std::string& text, const std::string& file) {
  try {
    return convert(YAML::Load(text), file);
  } catch (const YAML::Exception& e) {
    throw ConfigError(
        {file, e.mark.line >= 0 ? e.mark.line + 1 : 0, e.mark.column >= 0 ? e.mark.column + 1 : 0},
        "", "YAML syntax error: " + e.msg);
  }
}

ConfigPtr load_yaml_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError({path, 0, 0}, "", "cannot read file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_yaml(ss.str(), path);
}

}  // namespace fusegraph
