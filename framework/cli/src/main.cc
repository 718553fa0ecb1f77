// fusegraph: one binary, subcommands (DESIGN "Command line"). `run`, `plugins` and `graph` are the
// executable's own; the tools linked into it (simulate, evaluate, compare, calibrate) registered
// theirs (fusegraph/cli/subcommand.hpp).
#include <cstdio>
#include <exception>

#include "commands.hpp"
#include "fusegraph/cli/subcommand.hpp"
#include "fusegraph/version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"fusegraph: sensor-fusion pipelines for IMU orientation estimation"};
  app.set_version_flag("--version", FUSEGRAPH_VERSION);
  app.require_subcommand(1);
  int status = 0;
  fusegraph::cli::add_run_command(app, status);
  fusegraph::cli::add_plugins_command(app, status);
  fusegraph::cli::add_graph_command(app, status);
  fusegraph::cli::add_registered_subcommands(app, status);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fusegraph: error: %s\n", e.what());
    return status != 0 ? status : 1;
  }
  return status;
}
