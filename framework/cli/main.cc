// fusegraph: one binary, subcommands (DESIGN "Command line").
#include <unistd.h>

#include <cstdio>
#include <exception>

#include "commands.hpp"
#include "fusegraph/version.hpp"

namespace fusegraph::cli {
bool show_progress() { return isatty(STDERR_FILENO) != 0; }
}  // namespace fusegraph::cli

int main(int argc, char** argv) {
  CLI::App app{"fusegraph: sensor-fusion pipelines for IMU orientation estimation"};
  app.set_version_flag("--version", FUSEGRAPH_VERSION);
  app.require_subcommand(1);
  int status = 0;
  fusegraph::cli::add_run_command(app, status);
  fusegraph::cli::add_plugins_command(app, status);
  fusegraph::cli::add_graph_command(app, status);
#ifdef FUSEGRAPH_HAVE_CALIBRATE
  fusegraph::cli::add_calibrate_command(app, status);
#endif
#ifdef FUSEGRAPH_HAVE_SIMULATE
  fusegraph::cli::add_simulate_command(app, status);
#endif
#ifdef FUSEGRAPH_HAVE_EVALUATE
  fusegraph::cli::add_evaluate_command(app, status);
#endif
#ifdef FUSEGRAPH_HAVE_COMPARE
  fusegraph::cli::add_compare_command(app, status);
#endif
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
