// `--set node.param=value`: config overrides applied before a graph is built (contract in
// fusegraph/graph.hpp).
#include <memory>
#include <string>
#include <vector>

#include "fusegraph/config_tree.hpp"
#include "fusegraph/graph.hpp"

namespace fusegraph {
namespace {

ConfigPtr parse_override_value(const std::string& text, const std::string& label) {
  // `--set imu.path=-` means standard input (YAML would read a lone "-" as a list).
  ConfigPtr v = parse_yaml(text == "-" ? "'-'" : text, label);
  if (v->kind == ConfigNode::Kind::kNull && text.empty()) {
    v->kind = ConfigNode::Kind::kScalar;  // `--set a.b=` sets an empty string
  }
  auto relabel = [&](auto&& self, const ConfigPtr& n) -> void {
    n->where = {label, 0, 0};
    for (auto& i : n->items) self(self, i);
    for (auto& [k, c] : n->map) self(self, c);
  };
  relabel(relabel, v);
  return v;
}

ConfigPtr empty_map(const std::string& label) {
  auto map = std::make_shared<ConfigNode>();
  map->kind = ConfigNode::Kind::kMap;
  map->where = {label, 0, 0};
  return map;
}

}  // namespace

void apply_overrides(const ConfigPtr& root, const std::vector<std::string>& overrides) {
  for (const auto& o : overrides) {
    const std::string label = "--set " + o;
    const auto eq = o.find('=');
    const std::string path = o.substr(0, eq);
    const auto dot = path.find('.');
    if (eq == std::string::npos || dot == std::string::npos || dot == 0 || dot + 1 >= path.size()) {
      throw ConfigError({label, 0, 0}, "", "expected node.param=value");
    }
    const std::string node_name = path.substr(0, dot);
    auto nodes = root->get("nodes");
    auto spec = nodes ? nodes->get(node_name) : nullptr;
    if (!spec || spec->kind != ConfigNode::Kind::kMap) {
      throw ConfigError({label, 0, 0}, "", "no node named '" + node_name + "' in the config");
    }
    auto params = spec->get("params");
    if (!params || params->kind == ConfigNode::Kind::kNull) {
      params = empty_map(label);
      spec->set("params", params);
    }
    // Walk "a.b.c" under params, creating maps as needed.
    std::string rest = path.substr(dot + 1);
    ConfigPtr at = params;
    for (;;) {
      const auto d = rest.find('.');
      const std::string key = rest.substr(0, d);
      if (d == std::string::npos) {
        at->set(key, parse_override_value(o.substr(eq + 1), label));
        break;
      }
      auto next = at->get(key);
      if (!next || next->kind != ConfigNode::Kind::kMap) {
        next = empty_map(label);
        at->set(key, next);
      }
      at = next;
      rest = rest.substr(d + 1);
    }
  }
}

}  // namespace fusegraph
