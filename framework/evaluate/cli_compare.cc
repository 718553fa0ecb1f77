// `fusegraph compare CONFIG... --data FILE_OR_DIR... [--out DIR] [--jobs N] [--plots] [--yaw]
//                    [--set [PIPELINE:]node.param=value]...`
//
// Runs every pipeline CONFIG on every recording, `--jobs` runs at a time (default 2: the two
// cores), each run building its own Graph with its csv_source reading the recording and its
// csv_sink writing <out>/<pipeline>__<recording>.csv (and every imu_model reading the
// recording's <stem>_calibration.yaml when the simulator wrote one), exactly as `fusegraph
// evaluate` does, and scores it with the evaluation library (fusegraph/eval/trial.hpp). Writes
// <out>/results.md, results.csv and results.json (fusegraph/eval/compare.hpp) and prints the
// per-pipeline ranking. `--set P:node.param=value` applies to pipeline P only (an unknown P is a
// usage error). A failing run (bad config, missing column, ...) is reported and the others go on;
// the exit status is then 1. `--plots` runs scripts/plot_results.py over results.csv into
// <out>/figures (plot_script() says where the script is looked for).
#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "fusegraph/cli/subcommand.hpp"
#include "fusegraph/eval/compare.hpp"
#include "fusegraph/io/imu_calibration.hpp"

namespace fusegraph::cli {
namespace {

namespace fs = std::filesystem;

struct CompareArgs {
  std::vector<std::string> configs;
  std::vector<std::string> data;
  std::string out = "compare_out";
  std::vector<std::string> overrides;
  int jobs = 2;
  bool plots = false;
  eval::ReportOptions report;
  eval::EvaluationOptions options;
};

/// The plotting script: $FUSEGRAPH_PLOT_SCRIPT, else <prefix>/share/fusegraph/scripts/ next to
/// the installed executable (<prefix>/bin/fusegraph), else the source tree compiled in.
std::string plot_script() {
  if (const char* env = std::getenv("FUSEGRAPH_PLOT_SCRIPT")) return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed =
        exe.parent_path().parent_path() / "share" / "fusegraph" / "scripts" / "plot_results.py";
    if (fs::exists(installed)) return installed.string();
  }
  const fs::path source = fs::path(FUSEGRAPH_SOURCE_DIR) / "scripts" / "plot_results.py";
  if (fs::exists(source)) return source.string();
  throw std::runtime_error(
      "--plots: plot_results.py not found (set FUSEGRAPH_PLOT_SCRIPT or install fusegraph)");
}

/// The Python with matplotlib: $FUSEGRAPH_PYTHON, else Debian's /usr/bin/python3 (where
/// python3-matplotlib installs; a pyenv or venv python3 earlier on PATH may lack it), else python3.
std::string python() {
  if (const char* env = std::getenv("FUSEGRAPH_PYTHON")) return env;
  return fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
}

double cpu_seconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

int compare(const CompareArgs& a) {
  const std::vector<std::string> recordings = eval::find_recordings(a.data);
  const std::vector<std::string> pipelines = eval::compare_pipeline_names(a.configs);
  std::vector<eval::CompareOverride> overrides;
  try {
    overrides = eval::parse_compare_overrides(a.overrides, pipelines);
  } catch (const std::invalid_argument& e) {
    throw CLI::ValidationError("--set", e.what());
  }
  std::vector<bool> magnetometer;
  for (const std::string& c : a.configs) magnetometer.push_back(eval::reads_magnetometer(c));
  fs::create_directories(a.out);
  std::vector<eval::CompareRun> runs;
  for (std::size_t c = 0; c < a.configs.size(); ++c) {
    for (const std::string& rec : recordings) {
      runs.push_back(
          eval::prepare_compare_run(a.configs[c], pipelines[c], rec, a.out, magnetometer[c]));
    }
  }
  const double cpu_start = cpu_seconds();
  const auto wall_start = std::chrono::steady_clock::now();
  std::atomic<std::size_t> next{0}, finished{0};
  std::mutex print_mutex;
  const bool progress = show_progress();
  auto worker = [&] {
    for (std::size_t k = next++; k < runs.size(); k = next++) {
      eval::run_compare(runs[k], overrides, a.options);
      const std::size_t done = ++finished;
      if (progress) {
        std::lock_guard<std::mutex> lock(print_mutex);
        std::fprintf(stderr, "[%zu/%zu] %s on %s: %s (%.1f s)\n", done, runs.size(),
                     runs[k].pipeline.c_str(), runs[k].recording.c_str(),
                     runs[k].ok ? "ok" : "FAILED", runs[k].seconds);
      }
    }
  };
  const int jobs = std::max(1, std::min<int>(a.jobs, static_cast<int>(runs.size())));
  std::vector<std::thread> threads;
  threads.reserve(static_cast<std::size_t>(jobs));
  for (int j = 0; j < jobs; ++j) threads.emplace_back(worker);
  for (std::thread& t : threads) t.join();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const double cpu = cpu_seconds() - cpu_start;

  const std::string ranking = eval::write_compare_report(runs, pipelines, a.out, a.report);
  const fs::path out(a.out);
  if (!quiet()) std::printf("%s", ranking.c_str());
  int failed = 0;
  for (const eval::CompareRun& r : runs) {
    if (r.ok) continue;
    ++failed;
    std::fprintf(stderr, "FAILED: %s on %s: %s\n", r.pipeline.c_str(), r.recording.c_str(),
                 r.error.c_str());
  }
  if (!quiet()) {
    std::printf("%zu runs (%d failed) with %d jobs: wall %.2f s, CPU %.2f s (%.2f cores busy)\n",
                runs.size(), failed, jobs, wall, cpu, wall > 0 ? cpu / wall : 0.0);
    std::printf("tables: %s/results.{md,csv,json}\n", a.out.c_str());
  }
  if (a.plots) {
    const std::string cmd = python() + " \"" + plot_script() + "\" \"" +
                            (out / "results.csv").string() + "\" --out \"" +
                            (out / "figures").string() + "\"" + (a.report.yaw ? " --yaw" : "") +
                            " --jobs " + std::to_string(a.jobs);
    const auto plot_start = std::chrono::steady_clock::now();
    if (std::system(cmd.c_str()) != 0) {
      std::fprintf(stderr, "--plots: %s failed\n", cmd.c_str());
      return 1;
    }
    if (!quiet()) {
      std::printf(
          "figures: %s/figures (%.2f s)\n", a.out.c_str(),
          std::chrono::duration<double>(std::chrono::steady_clock::now() - plot_start).count());
    }
  }
  return failed > 0 ? 1 : 0;
}

}  // namespace

void add_compare_command(CLI::App& app, int& status) {
  auto* cmd = app.add_subcommand(
      "compare", "run several pipelines on several recordings in parallel and tabulate");
  auto a = std::make_shared<CompareArgs>();
  cmd->add_option("configs", a->configs, "pipeline YAML files")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--data,--dataset", a->data,
                  "recordings: BROAD .csv.gz or simulator logs, or folders of them")
      ->required();
  cmd->add_option("--out,-o", a->out, "folder for outputs and results.{md,csv,json} (created)");
  cmd->add_option("--jobs,-j", a->jobs, "runs at a time (threads)")->check(CLI::Range(1, 64));
  cmd->add_option("--set", a->overrides,
                  "override a parameter: node.param=value in every pipeline, "
                  "PIPELINE:node.param=value in that one (repeatable)");
  cmd->add_option("--nis-dof", a->options.nis_dof, "measurement dimension of the NIS")
      ->check(CLI::Range(1, 100));
  cmd->add_flag("--plots", a->plots, "draw figures with scripts/plot_results.py (matplotlib)");
  cmd->add_flag(
      "--yaw", a->report.yaw,
      "show heading and yaw of 6D pipelines (no magnetometer) too, in tables and figures");
  cmd->callback([a, &status] { status = compare(*a); });
}

FUSEGRAPH_CLI_SUBCOMMAND("compare", add_compare_command);

}  // namespace fusegraph::cli
