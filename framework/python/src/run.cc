// fusegraph.run: a pipeline file as `fusegraph run` runs it, or on tables in memory
// (memory_nodes.hpp), and read_csv (the framework's CSV reader, for exact numbers).
#include <filesystem>
#include <limits>
#include <map>

#include "binding.hpp"
#include "fusegraph/config_tree.hpp"
#include "fusegraph/eval/trial.hpp"
#include "fusegraph/io/csv.hpp"
#include "memory_nodes.hpp"

namespace fusegraph::python {
namespace {

namespace fs = std::filesystem;

/// (header, rows × columns array).
py::tuple table_tuple(std::vector<std::string> header, std::vector<double> values) {
  const std::size_t cols = header.size();
  const std::size_t rows = cols == 0 ? 0 : values.size() / cols;
  auto* heap = new std::vector<double>(std::move(values));
  py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<double>*>(p); });
  py::array_t<double> array({rows, cols}, heap->data(), owner);
  return py::make_tuple(std::move(header), array);
}

py::tuple read_csv(const std::string& path) {
  std::vector<std::string> header;
  std::vector<double> values;
  {
    py::gil_scoped_release release;
    CsvReader in(path, {.allow_empty = true});
    header = in.header();
    while (in.next()) {
      const auto row = in.values();
      values.insert(values.end(), row.begin(), row.end());
    }
  }
  return table_tuple(std::move(header), std::move(values));
}

/// `fusegraph run CONFIG --set ...`: the graph built and run as the CLI does; returns the summary
/// and the file each csv_sink wrote (from its report).
py::dict run_file(const std::string& config, const std::vector<std::string>& overrides) {
  RunSummary summary;
  std::vector<std::pair<std::string, std::string>> sinks;
  {
    py::gil_scoped_release release;
    GraphOptions options;
    options.overrides = overrides;
    Graph graph = Graph::from_file(config, options);
    summary = graph.run();
    for (const auto& node : summary.reports) {
      if (graph.node_type(node.node) != "csv_sink") continue;
      for (const auto& line : node.report.lines()) {
        if (line.name == "rows written") sinks.emplace_back(node.node, line.note);
      }
    }
  }
  py::dict files;
  for (const auto& [name, path] : sinks) files[py::str(name)] = path;
  py::dict d;
  d["summary"] = summary_dict(summary);
  d["sinks"] = files;
  return d;
}

ConfigPtr scalar(const std::string& text, const Location& where) {
  auto n = std::make_shared<ConfigNode>();
  n->kind = ConfigNode::Kind::kScalar;
  n->scalar = text;
  n->quoted = true;
  n->where = where;
  return n;
}

/// Gives node `name` the type `type` and the parameter `key: token`.
void substitute(const ConfigPtr& root, const std::string& name, const std::string& type,
                const std::string& key, const std::string& token) {
  const ConfigPtr node = root->get("nodes")->get(name);
  const ConfigPtr type_node = node->get("type");
  type_node->scalar = type;
  ConfigPtr params = node->get("params");
  if (!params || params->kind == ConfigNode::Kind::kNull) {
    params = std::make_shared<ConfigNode>();
    params->kind = ConfigNode::Kind::kMap;
    params->where = node->where;
    node->set("params", params);
  }
  params->set(key, scalar(token, params->where));
}

/// Releases the store's tokens at the end of a run, however it ends.
struct Tokens {
  std::vector<std::string> list;
  ~Tokens() {
    for (const auto& t : list) MemoryStore::instance().release(t);
  }
};

/// The pipeline on in-memory tables: `tables` maps a csv_source node (or "" for the config's
/// only one) to its columns; every csv_sink is captured. Returns {sink: (header, array)}.
py::dict run_memory(const std::string& config, const std::vector<std::string>& overrides,
                    const std::map<std::string, std::map<std::string, py::array>>& tables) {
  std::map<std::string, std::shared_ptr<const Table>> converted;
  for (const auto& [node, columns] : tables) {
    auto table = std::make_shared<Table>();
    for (const auto& [name, array] : columns) {
      const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(array);
      if (!a || a.ndim() != 1) {
        throw py::value_error("data column '" + name + "' must be a 1-D array of numbers");
      }
      const auto n = static_cast<std::size_t>(a.shape(0));
      if (!table->columns.empty() && n != table->rows()) {
        throw py::value_error("data column '" + name + "' has " + std::to_string(n) +
                              " rows, column '" + table->names.front() + "' " +
                              std::to_string(table->rows()));
      }
      table->names.push_back(name);
      table->columns.emplace_back(a.data(), a.data() + n);
    }
    converted[node] = std::move(table);
  }
  std::vector<std::pair<std::string, std::shared_ptr<Capture>>> captures;
  {
    py::gil_scoped_release release;
    Tokens tokens;
    const ConfigPtr root = load_yaml_file(config);
    const std::vector<std::string> sources = eval::nodes_of_type(root, "csv_source");
    for (const auto& [node, table] : converted) {
      std::string target = node;
      if (target.empty()) {
        if (sources.size() != 1) {
          throw std::invalid_argument(config + " has " + std::to_string(sources.size()) +
                                      " csv_source nodes: give data as {node name: table}");
        }
        target = sources.front();
      } else if (std::find(sources.begin(), sources.end(), target) == sources.end()) {
        throw std::invalid_argument("data for '" + target + "', which is not a csv_source of " +
                                    config);
      }
      tokens.list.push_back(MemoryStore::instance().add_table(table));
      substitute(root, target, "memory_source", "table", tokens.list.back());
    }
    for (const std::string& sink : eval::nodes_of_type(root, "csv_sink")) {
      auto capture = std::make_shared<Capture>();
      tokens.list.push_back(MemoryStore::instance().add_capture(capture));
      substitute(root, sink, "memory_sink", "capture", tokens.list.back());
      captures.emplace_back(sink, capture);
    }
    Registry registry;
    registry.add_static(memory_manifest(), "fusegraph python");  // before the plugin scan
    GraphOptions options;
    options.overrides = overrides;
    options.registry = &registry;
    options.scan_plugins = true;
    Graph graph = Graph::from_config(root, fs::absolute(config).parent_path().string(), options);
    graph.run();
  }
  py::dict out;
  for (auto& [name, capture] : captures) {
    out[py::str(name)] = table_tuple(capture->header, std::move(capture->values));
  }
  return out;
}

}  // namespace

void bind_run(py::module_& m) {
  m.def("read_csv", &read_csv, py::arg("path"),
        "A CSV or .csv.gz file read by fusegraph's reader: (header, 2-D float array, NaN "
        "where empty).");
  m.def("run_file", &run_file, py::arg("config"), py::arg("overrides"),
        "Runs a pipeline file as `fusegraph run` does; returns its summary and sink files.");
  m.def("run_memory", &run_memory, py::arg("config"), py::arg("overrides"), py::arg("tables"),
        "Runs a pipeline with its csv_source(s) fed from memory and its csv_sinks captured.");
}

}  // namespace fusegraph::python
