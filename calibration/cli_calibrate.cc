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
    if (!quiet()) {
      std::printf("%s", calib::summary_table(outcomes).c_str());
      std::printf("summary: %s, %s\n", summaries[0].c_str(), summaries[1].c_str());
      for (const auto& r : outcomes) {  // what the static detection refused, and why
        if (!r.noise_output.empty()) {
          std::printf("%s: noise file %s\n", r.imu.c_str(), r.noise_output.c_str());
        }
        if (!r.report) continue;
        for (const auto& d : r.report->dropped) {
          std::printf("%s: not static, %.2f-%.2f s: %s\n", r.imu.c_str(), d.begin_s, d.end_s,
                      d.reason.c_str());
        }
        for (const auto& m : r.report->models) {  // README "Model selection"
          std::printf("%s: model: %s: %s\n", r.imu.c_str(), m.terms.c_str(), m.reason.c_str());
        }
        for (const auto& w : r.report->warnings) {
          std::printf("%s: warning: %s\n", r.imu.c_str(), w.c_str());
        }
      }
    }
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
