// `fusegraph graph CONFIG [--dot]`: validate a pipeline and show it.
#include <cstdio>

#include "commands.hpp"
#include "fusegraph/graph.hpp"

namespace fusegraph::cli {

void add_graph_command(CLI::App& app, int& status) {
  auto* cmd = app.add_subcommand("graph", "validate a pipeline and show it");
  auto config = std::make_shared<std::string>();
  auto overrides = std::make_shared<std::vector<std::string>>();
  auto dot = std::make_shared<bool>(false);
  cmd->add_option("config", *config, "pipeline YAML")->required();
  cmd->add_option("--set", *overrides, "override a parameter: node.param=value (repeatable)");
  cmd->add_flag("--dot", *dot, "print Graphviz dot instead of text");
  cmd->callback([=, &status] {
    GraphOptions options;
    options.overrides = *overrides;
    const Graph graph = Graph::from_file(*config, options);
    std::printf("%s", (*dot ? graph.dot() : graph.describe()).c_str());
    status = 0;
  });
}

}  // namespace fusegraph::cli
