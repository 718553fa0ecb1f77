// The executable's own subcommands (run, plugins, graph). Each lives in its own file and adds
// itself to the CLI11 app; its callback stores the process exit code in `status`. The tools'
// subcommands register themselves instead (fusegraph/cli/subcommand.hpp).
#pragma once

#include <CLI/CLI.hpp>

#include "fusegraph/cli/subcommand.hpp"

namespace fusegraph::cli {

void add_run_command(CLI::App& app, int& status);
void add_plugins_command(CLI::App& app, int& status);
void add_graph_command(CLI::App& app, int& status);

}  // namespace fusegraph::cli
