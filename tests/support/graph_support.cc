// Graphs from the static registry, run-report lookup, YAML templates and the hybrid pipeline YAML.
#include "fusegraph/plugin.hpp"
#include "fusegraph_test_support.hpp"

namespace fusegraph::test_support {

Registry& static_registry() {
  static Registry registry = [] {
    Registry r;
    r.add_static(detail::local_manifest());
    return r;
  }();
  return registry;
}

GraphOptions static_graph_options(std::vector<std::string> overrides) {
  GraphOptions o;
  o.registry = &static_registry();
  o.scan_plugins = false;
  o.overrides = std::move(overrides);
  return o;
}

Graph build_graph(const std::string& yaml, const std::string& base_dir,
                  std::vector<std::string> overrides, const std::string& file_name) {
  return Graph::from_yaml(yaml, file_name, base_dir, static_graph_options(std::move(overrides)));
}

std::int64_t report_count(const RunSummary& summary, const std::string& node,
                          const std::string& line) {
  for (const auto& r : summary.reports) {
    if (r.node != node) continue;
    for (const auto& l : r.report.lines()) {
      if (l.name == line) return l.count;
    }
  }
  return -1;
}

std::string replace_all(std::string s, const std::string& what, const std::string& with) {
  for (std::size_t at = 0; (at = s.find(what, at)) != std::string::npos; at += with.size()) {
    s.replace(at, what.size(), with);
  }
  return s;
}

std::string imu_csv_source_yaml(const std::string& path) {
  return "  imu:\n"
         "    type: csv_source\n"
         "    params:\n"
         "      path: " +
         path +
         "\n"
         "      outputs:\n"
         "        gyro:  {type: vector3, columns: [gx, gy, gz]}\n"
         "        accel: {type: vector3, columns: [ax, ay, az]}\n";
}

std::string connection_lines(std::initializer_list<std::string_view> edges) {
  std::string y;
  for (const std::string_view edge : edges) y += "  - " + std::string(edge) + "\n";
  return y;
}

std::string HybridPipelineYaml::nodes() const {
  auto node = [](const char* name, const char* type, const std::string& params) {
    std::string line = std::string("  ") + name + ": {type: " + type;
    if (!params.empty()) line += ", params: {" + params + "}";
    return line + "}\n";
  };
  std::string y = node("monitor", "gravity_monitor", monitor_params);
  if (with_window) y += node("window", "adaptive_window", window_params);
  return y + node("hybrid", "hybrid_filter", hybrid_params);
}

std::string HybridPipelineYaml::connections() const {
  std::string y =
      "  - imu.accel -> monitor.accel\n"
      "  - imu.gyro -> monitor.gyro\n";
  if (with_window) {
    y += "  - imu.accel -> window.accel\n"
         "  - monitor.qri -> window.qri\n";
  }
  y += "  - imu.gyro -> hybrid.gyro\n"
       "  - imu.accel -> hybrid.accel\n"
       "  - monitor.qri -> hybrid.qri\n"
       "  - monitor.gamma_f -> hybrid.gamma_f\n";
  if (with_window) {
    y += "  - window.gamma_aew -> hybrid.gamma_aew\n"
         "  - window.window -> hybrid.window\n"
         "  - window.rate -> hybrid.rate\n";
  }
  return y;
}

}  // namespace fusegraph::test_support
