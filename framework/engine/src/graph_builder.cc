// Building a graph from its config: nodes, parameters, connections, checks, execution order.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "graph_impl.hpp"

namespace fusegraph {
namespace {

// "a.out -> b.in" → {a, out, b, in}; false if malformed.
bool split_connection(const std::string& s, std::string part[4]) {
  const auto arrow = s.find("->");
  if (arrow == std::string::npos) return false;
  auto trim = [](const std::string& x) {
    const auto b = x.find_first_not_of(" \t");
    const auto e = x.find_last_not_of(" \t");
    return b == std::string::npos ? std::string() : x.substr(b, e - b + 1);
  };
  const std::string lhs = trim(s.substr(0, arrow));
  const std::string rhs = trim(s.substr(arrow + 2));
  const auto d1 = lhs.find('.');
  const auto d2 = rhs.find('.');
  if (d1 == std::string::npos || d2 == std::string::npos) return false;
  part[0] = lhs.substr(0, d1);
  part[1] = lhs.substr(d1 + 1);
  part[2] = rhs.substr(0, d2);
  part[3] = rhs.substr(d2 + 1);
  for (int i = 0; i < 4; ++i) {
    if (part[i].empty()) return false;
  }
  return true;
}

std::string port_list(const std::vector<Ports::Declared>& ports) {
  std::string s;
  for (const auto& p : ports) s += (s.empty() ? "" : ", ") + p.name;
  return s.empty() ? "none" : s;
}

std::string type_label(const PortType& t) {
  return t.name + " (dimension " + std::to_string(t.dim) + ")";
}

void expect_keys(const ConfigNode& map, const std::string& scope,
                 const std::vector<std::string>& allowed) {
  for (const auto& [k, v] : map.map) {
    if (std::find(allowed.begin(), allowed.end(), k) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw ConfigError(v->where, scope.empty() ? k : scope + "." + k,
                        "unknown key (expected one of: " + list + ")");
    }
  }
}

class Builder {
 public:
  Builder(ConfigPtr root, std::string base_dir, const GraphOptions& options)
      : root_(std::move(root)), base_dir_(std::move(base_dir)), options_(options) {}

  std::unique_ptr<Graph::Impl> build() {
    if (root_->kind != ConfigNode::Kind::kMap) {
      throw ConfigError(root_->where, "", "a pipeline config must be a map with 'nodes'");
    }
    expect_keys(*root_, "", {"plugin_path", "nodes", "connections", "description"});
    load_plugins();
    g_ = std::make_unique<Graph::Impl>();
    create_nodes();
    find_clock();
    allocate_outputs();
    connect();
    check_inputs();
    schedule();
    return std::move(g_);
  }

 private:
  void load_plugins() {
    std::vector<std::string> dirs;
    if (auto pp = root_->get("plugin_path")) {
      std::vector<ConfigPtr> items;
      if (pp->kind == ConfigNode::Kind::kScalar) {
        items.push_back(pp);
      } else if (pp->kind == ConfigNode::Kind::kSequence) {
        items = pp->items;
      } else if (pp->kind != ConfigNode::Kind::kNull) {
        throw ConfigError(pp->where, "plugin_path", "expected a folder or a list of folders");
      }
      for (const auto& it : items) {
        if (it->kind != ConfigNode::Kind::kScalar) {
          throw ConfigError(it->where, "plugin_path", "expected a folder name");
        }
        std::filesystem::path p(it->scalar);
        dirs.push_back(p.is_absolute() ? p.string()
                                       : (std::filesystem::path(base_dir_) / p).string());
      }
    }
    if (options_.registry) {
      registry_ = options_.registry;
      if (options_.scan_plugins) registry_->scan(Registry::search_path(dirs));
    } else {
      own_registry_.scan(Registry::search_path(dirs));
      registry_ = &own_registry_;
    }
  }

  void create_nodes() {
    auto nodes = root_->get("nodes");
    if (!nodes || nodes->kind != ConfigNode::Kind::kMap || nodes->map.empty()) {
      throw ConfigError(nodes ? nodes->where : root_->where, "nodes",
                        "expected a map of nodes (name: {type: ..., params: {...}})");
    }
    // Duplicate names are rejected by the YAML reader (duplicate key, with its line).
    for (const auto& [name, spec] : nodes->map) {
      const std::string scope = "nodes." + name;
      if (name.find('.') != std::string::npos || name.find(' ') != std::string::npos) {
        throw ConfigError(spec->where, scope, "a node name may not contain '.' or spaces");
      }
      if (spec->kind != ConfigNode::Kind::kMap) {
        throw ConfigError(spec->where, scope, "expected {type: ..., params: {...}}");
      }
      expect_keys(*spec, scope, {"type", "params", "description"});
      auto type = spec->get("type");
      if (!type || type->kind != ConfigNode::Kind::kScalar) {
        throw ConfigError(type ? type->where : spec->where, scope + ".type",
                          "every node needs a type");
      }
      NodeRecord rec;
      rec.name = name;
      rec.type = type->scalar;
      rec.where = spec->where;
      try {
        rec.node = registry_->create(rec.type);
      } catch (const PluginError& e) {
        // `input` exists only in a Pipeline's registry: say where it belongs.
        throw ConfigError(type->where, scope + ".type",
                          rec.type == "input"
                              ? std::string("an 'input' node is set by a host program through "
                                            "fusegraph::Pipeline (fusegraph/pipeline.hpp); to "
                                            "run from a file, use a source such as csv_source")
                              : std::string(e.what()));
      }
      detail::GraphAccess::set_name(*rec.node, name);
      // A node written without params still reads them from a map at its own line, so that
      // "required parameter missing" names the file and line like every other error.
      ConfigPtr params_node = spec->get("params");
      if (!params_node || params_node->kind == ConfigNode::Kind::kNull) {
        const Location where = params_node ? params_node->where : spec->where;
        params_node = std::make_shared<ConfigNode>();
        params_node->kind = ConfigNode::Kind::kMap;
        params_node->where = where;
      }
      Params params(params_node, scope + ".params", base_dir_);
      try {
        rec.node->configure(params, rec.ports);
      } catch (const ConfigError&) {
        throw;
      } catch (const std::exception& e) {
        throw ConfigError(spec->where, scope, e.what());
      }
      params.check_all_used();
      g_->nodes.push_back(std::move(rec));
    }
  }

  void allocate_outputs() {
    size_t total = 0;
    for (const auto& n : g_->nodes) {
      for (const auto& p : n.ports.outputs()) total += static_cast<size_t>(p.type.dim);
    }
    g_->storage = std::make_unique<double[]>(std::max<size_t>(total, 1));
    double* next = g_->storage.get();
    for (auto& n : g_->nodes) {
      for (const auto& p : n.ports.outputs()) {
        PortValue& v = detail::GraphAccess::storage(*p.output);
        v.data = next;
        v.dim = p.type.dim;
        v.valid = false;
        next += p.type.dim;
      }
    }
  }

  size_t find_node(const std::string& name, const Location& where) const {
    for (size_t i = 0; i < g_->nodes.size(); ++i) {
      if (g_->nodes[i].name == name) return i;
    }
    throw ConfigError(where, "connections", "unknown node '" + name + "'");
  }

  void connect() {
    auto conns = root_->get("connections");
    if (!conns || conns->kind == ConfigNode::Kind::kNull) return;
    if (conns->kind != ConfigNode::Kind::kSequence) {
      throw ConfigError(conns->where, "connections", "expected a list of 'node.out -> node.in'");
    }
    for (const auto& item : conns->items) {
      std::string part[4];
      if (item->kind != ConfigNode::Kind::kScalar || !split_connection(item->scalar, part)) {
        throw ConfigError(
            item->where, "connections",
            "expected 'node.output -> node.input', got '" +
                (item->kind == ConfigNode::Kind::kScalar ? item->scalar : item->kind_name()) + "'");
      }
      Connection c{};
      c.where = item->where;
      c.from_node = find_node(part[0], c.where);
      c.to_node = find_node(part[2], c.where);
      NodeRecord& a = g_->nodes[c.from_node];
      NodeRecord& b = g_->nodes[c.to_node];
      const auto& outs = a.ports.outputs();
      const auto& ins = b.ports.inputs();
      auto o = std::find_if(outs.begin(), outs.end(), [&](auto& p) { return p.name == part[1]; });
      if (o == outs.end()) {
        throw ConfigError(c.where, "connections",
                          "node '" + a.name + "' (" + a.type + ") has no output '" + part[1] +
                              "' (outputs: " + port_list(outs) + ")");
      }
      auto i = std::find_if(ins.begin(), ins.end(), [&](auto& p) { return p.name == part[3]; });
      if (i == ins.end()) {
        throw ConfigError(c.where, "connections",
                          "node '" + b.name + "' (" + b.type + ") has no input '" + part[3] +
                              "' (inputs: " + port_list(ins) + ")");
      }
      if (!i->type.is_any() && !(i->type == o->type)) {
        throw ConfigError(c.where, "connections",
                          "type mismatch: " + a.name + "." + o->name + " is " +
                              type_label(o->type) + " but " + b.name + "." + i->name + " takes " +
                              type_label(i->type));
      }
      if (i->type.is_any() && i->fixed_dim != Eigen::Dynamic && i->fixed_dim != o->type.dim) {
        throw ConfigError(c.where, "connections",
                          "dimension mismatch: " + b.name + "." + i->name + " takes dimension " +
                              std::to_string(i->fixed_dim));
      }
      c.from_port = static_cast<size_t>(o - outs.begin());
      c.to_port = static_cast<size_t>(i - ins.begin());
      for (const auto& prev : g_->connections) {
        if (prev.to_node == c.to_node && prev.to_port == c.to_port) {
          throw ConfigError(c.where, "connections",
                            "two writers into " + b.name + "." + i->name + " (the first at line " +
                                std::to_string(prev.where.line) + ")");
        }
      }
      detail::GraphAccess::bind(*i->input, *o->output, o->type);
      g_->connections.push_back(c);
    }
  }

  void check_inputs() {
    for (const auto& n : g_->nodes) {
      for (const auto& p : n.ports.inputs()) {
        if (!p.optional && !p.input->connected()) {
          throw ConfigError(n.where, "nodes." + n.name,
                            "input '" + p.name + "' (" + type_label(p.type) + ") is not connected");
        }
        if (!p.input->connected()) detail::GraphAccess::set_type(*p.input, p.type);
      }
    }
  }

  // The clock is the first source in file order.
  void find_clock() {
    for (size_t i = 0; i < g_->nodes.size(); ++i) {
      if (auto* source = dynamic_cast<Source*>(g_->nodes[i].node.get())) {
        g_->clock = i;
        g_->clock_source = source;
        return;
      }
    }
    throw ConfigError(root_->get("nodes")->where, "nodes",
                      "the graph has no source node (e.g. csv_source) to drive it");
  }

  /// Names one cycle exactly, in its order. Every node Kahn's algorithm left over has a
  /// predecessor left over (a feedthrough edge), so walking back along those must repeat a node:
  /// the walk from its first visit on is a cycle (nodes only downstream of it are not named).
  [[noreturn]] void throw_cycle(const std::vector<bool>& done) const {
    const size_t n = g_->nodes.size();
    std::vector<const Connection*> pred_edge(n, nullptr);
    for (const auto& c : g_->connections) {
      if (!done[c.from_node] && !done[c.to_node] && g_->nodes[c.to_node].node->feedthrough() &&
          pred_edge[c.to_node] == nullptr) {
        pred_edge[c.to_node] = &c;
      }
    }
    size_t at = 0;
    while (done[at]) ++at;
    std::vector<int> visited(n, -1);
    std::vector<size_t> walk;  // backwards
    while (visited[at] < 0) {
      visited[at] = static_cast<int>(walk.size());
      walk.push_back(at);
      at = pred_edge[at]->from_node;
    }
    // walk[visited[at]] .. walk.back() is the cycle, backwards; name it forwards from `at`.
    std::string members = g_->nodes[at].name;
    for (size_t k = walk.size(); k-- > static_cast<size_t>(visited[at]);) {
      members += " -> " + g_->nodes[walk[k]].name;
    }
    // The connection that closes it: into `at` from the last node of the walk.
    throw ConfigError(pred_edge[at]->where, "connections",
                      "cycle " + members + " (insert a 'delay' node to feed a value back)");
  }

  void schedule() {
    const size_t n = g_->nodes.size();
    // Kahn's algorithm; edges into a non-feedthrough node do not order it (it latches later).
    std::vector<std::vector<size_t>> succ(n);
    std::vector<int> indegree(n, 0);
    for (const auto& c : g_->connections) {
      if (!g_->nodes[c.to_node].node->feedthrough()) continue;
      succ[c.from_node].push_back(c.to_node);
      ++indegree[c.to_node];
    }
    std::vector<bool> done(n, false);
    std::vector<size_t> order;
    while (order.size() < n) {
      size_t pick = n;
      for (size_t i = 0; i < n; ++i) {  // lowest file index first: deterministic, readable order
        if (!done[i] && indegree[i] == 0) {
          pick = i;
          break;
        }
      }
      if (pick == n) break;
      done[pick] = true;
      order.push_back(pick);
      for (size_t s : succ[pick]) --indegree[s];
    }
    if (order.size() < n) throw_cycle(done);
    for (size_t i : order) {
      if (i == g_->clock) continue;
      g_->order.push_back(i);
      g_->stepped.push_back(g_->nodes[i].node.get());
    }
    for (auto& rec : g_->nodes) {
      if (!rec.node->feedthrough()) g_->latched.push_back(rec.node.get());
    }
  }

  ConfigPtr root_;
  std::string base_dir_;
  const GraphOptions& options_;
  Registry own_registry_;
  Registry* registry_ = nullptr;
  std::unique_ptr<Graph::Impl> g_;
};

}  // namespace

Graph Graph::from_config(ConfigPtr root, const std::string& base_dir, const GraphOptions& options) {
  apply_overrides(root, options.overrides);
  return Graph(Builder(std::move(root), base_dir, options).build());
}

Graph Graph::from_yaml(const std::string& yaml, const std::string& name,
                       const std::string& base_dir, const GraphOptions& options) {
  return from_config(parse_yaml(yaml, name), base_dir, options);
}

Graph Graph::from_file(const std::string& path, const GraphOptions& options) {
  const std::string dir = std::filesystem::absolute(path).parent_path().string();
  return from_config(load_yaml_file(path), dir, options);
}

}  // namespace fusegraph
