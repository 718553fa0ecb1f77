// fusegraph: one binary, subcommands (DESIGN "Command line"). `run`, `plugins` and `graph` are the
// executable's own; the tools linked into it (simulate, evaluate, compare, calibrate) registered
// theirs (fusegraph/cli/subcommand.hpp).
#include <cstdio>
#include <exception>

#include "commands.hpp"
#include "fusegraph/cli/subcommand.hpp"
#include "fusegraph/version.hpp"

namespace {

/// Builds the app and runs the chosen subcommand; returns the exit code. Usage errors are CLI11's
/// (its message, exit code 2); any other exception propagates to main().
int run(int argc, char** argv, int& status) {
  CLI::App app{"fusegraph: sensor-fusion pipelines for IMU orientation estimation"};
  app.set_version_flag("--version", FUSEGRAPH_VERSION);
  app.require_subcommand(1);
  fusegraph::cli::add_run_command(app, status);
  fusegraph::cli::add_plugins_command(app, status);
  fusegraph::cli::add_graph_command(app, status);
  fusegraph::cli::add_registered_subcommands(app, status);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  int status = 0;
  try {
    return run(argc, argv, status);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fusegraph: error: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "fusegraph: error: unknown exception\n");
  }
  return status != 0 ? status : 1;
}
