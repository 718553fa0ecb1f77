// `fusegraph simulate SCENARIO.yaml [--out DIR] [--seed N]`: synthetic biped IMU logs with ground
// truth (ALGORITHM §8.1; file formats in fusegraph/sim/scenario.hpp).
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "fusegraph/cli/subcommand.hpp"
#include "fusegraph/sim/scenario.hpp"

namespace fusegraph::cli {

void add_simulate_command(CLI::App& app, int& status) {
  auto* cmd = app.add_subcommand("simulate", "synthetic biped IMU logs with ground truth");
  auto scenario_path = std::make_shared<std::string>();
  auto out_dir = std::make_shared<std::string>(".");
  auto seed = std::make_shared<std::optional<std::uint64_t>>();
  cmd->add_option("scenario", *scenario_path, "scenario YAML (configs/scenarios/)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out,-o", *out_dir, "output folder (created if missing)");
  cmd->add_option("--seed", *seed, "random seed (overrides the scenario's)");
  cmd->callback([=, &status] {
    sim::Scenario scenario = sim::load_scenario(*scenario_path);
    if (seed->has_value()) scenario.seed = **seed;
    const sim::SimulationResult r = sim::simulate_to_files(scenario, *out_dir);
    status = 0;
    if (quiet()) return;
    std::printf("%s: %lld samples, %.1f s at %g Hz, seed %llu, layout %s\n", scenario.name.c_str(),
                static_cast<long long>(r.samples), r.duration, scenario.errors.sample_rate,
                static_cast<unsigned long long>(scenario.seed), scenario.channels.layout.c_str());
    std::printf("  quasi-static fraction %.3f, temperature %.1f..%.1f °C\n",
                r.quasi_static_fraction, r.temperature_min, r.temperature_max);
    std::printf("  raw log      %s\n  ground truth %s\n  channels     %s\n", r.raw_path.c_str(),
                r.truth_path.c_str(), r.calibration_path.c_str());
    if (!r.faults_path.empty()) {
      std::string events;
      for (int t = 0; t < sim::kFaultTypeCount; ++t) {
        const std::int64_t n = r.fault_events[static_cast<std::size_t>(t)];
        if (n == 0) continue;
        events += (events.empty() ? "" : ", ") +
                  std::string(sim::fault_type_name(static_cast<sim::FaultType>(t))) + " " +
                  std::to_string(n);
      }
      std::printf("  faults       %s: %s events; %lld rows written with a fault, %lld dropped\n",
                  r.faults_path.c_str(), events.empty() ? "no" : events.c_str(),
                  static_cast<long long>(r.faulted_rows),
                  static_cast<long long>(r.samples - r.rows_written));
    }
  });
}

FUSEGRAPH_CLI_SUBCOMMAND("simulate", add_simulate_command);

}  // namespace fusegraph::cli
