// `fusegraph calibrate JOB.yaml [--jobs N]` (DESIGN "Command line"): progress on a terminal
// only, one summary table, exit code 1 if any log failed (the others still run).
#include <cstdio>

#include "fusegraph/calibration/job.hpp"
#include "fusegraph/cli/subcommand.hpp"

namespace fusegraph::cli {

void add_calibrate_command(CLI::App& app, int& status) {
  auto* cmd = app.add_subcommand("calibrate", "IMU calibration with Ceres (one log or a batch)");
  auto job_file = std::make_shared<std::string>();
  auto jobs = std::make_shared<int>(0);
  cmd->add_option("job", *job_file, "calibration job YAML (calibration/README.md)")->required();
  cmd->add_option("--jobs,-j", *jobs, "parallel workers (default: the job's `jobs`, 2)");
  cmd->callback([=, &status] {
    const calib::CalibrationJob job = calib::load_calibration_job(*job_file);
    const int workers = *jobs > 0 ? *jobs : job.jobs;
    const auto outcomes = calib::run_calibration_job(job, workers, show_progress());
    const std::vector<std::string> summaries = calib::write_batch_summary(job, outcomes);
    if (!quiet()) std::printf("%s", calib::batch_report_text(outcomes, summaries).c_str());
    bool failed = false;
    for (const auto& r : outcomes) {
      if (!r.ok()) {
        failed = true;
        std::fprintf(stderr, "fusegraph calibrate: %s: %s\n", r.log.c_str(), r.error.c_str());
      }
    }
    status = failed ? 1 : 0;
  });
}

FUSEGRAPH_CLI_SUBCOMMAND("calibrate", add_calibrate_command);

}  // namespace fusegraph::cli
