// The `fusegraph` subcommands. Each lives in its own file and adds itself to the CLI11 app; its
// callback stores the process exit code in `status`. Errors are thrown as std::exception and
// printed by main() as one line on stderr (exit code 1).
#pragma once

#include <CLI/CLI.hpp>

namespace fusegraph::cli {

/// True when progress should be shown (stderr is a terminal).
bool show_progress();

void add_run_command(CLI::App& app, int& status);
void add_plugins_command(CLI::App& app, int& status);
void add_graph_command(CLI::App& app, int& status);
void add_calibrate_command(CLI::App& app, int& status);
void add_simulate_command(CLI::App& app, int& status);
void add_evaluate_command(CLI::App& app, int& status);
void add_compare_command(CLI::App& app, int& status);

}  // namespace fusegraph::cli
