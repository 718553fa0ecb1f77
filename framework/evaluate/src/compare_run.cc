// `fusegraph compare`'s runs: one pipeline on one recording (fusegraph/eval/compare.hpp). The CLI
// (cli_compare.cc) and the Python package (framework/python) both run through here.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>

#include "fusegraph/config_tree.hpp"
#include "fusegraph/eval/compare.hpp"
#include "fusegraph/graph.hpp"
#include "fusegraph/io/imu_calibration.hpp"

namespace fusegraph::eval {
namespace {

namespace fs = std::filesystem;

std::string only_node(const ConfigPtr& root, const std::string& type, const std::string& config) {
  const auto found = nodes_of_type(root, type);
  if (found.size() != 1) {
    throw std::runtime_error(config + ": compare needs exactly one " + type + " node, found " +
                             std::to_string(found.size()));
  }
  return found.front();
}

std::string yaml_quoted(const std::string& path) {
  return "\"" + fs::absolute(path).string() + "\"";
}

/// Graph construction loads plugin libraries through one registry scan; it is serialised so
/// that runs on different threads never scan or dlopen concurrently. Running is parallel.
std::mutex build_mutex;

}  // namespace

std::vector<std::string> broad_groups(const std::string& recording, const std::string& name) {
  const fs::path index = fs::path(recording).parent_path() / "trials.json";
  std::vector<std::string> groups;
  if (!fs::exists(index)) return groups;
  const ConfigPtr trials = load_yaml_file(index.string());  // JSON is YAML
  const ConfigPtr trial = trials->get(name);
  const ConfigPtr list = trial ? trial->get("groups") : nullptr;
  if (list) {
    for (const ConfigPtr& g : list->items) groups.push_back(g->scalar);
  }
  return groups;
}

CompareOverride split_compare_override(const std::string& text) {
  const std::size_t colon = text.find(':');
  if (colon != std::string::npos && colon < text.find('=')) {
    return {true, text.substr(0, colon), text.substr(colon + 1)};
  }
  return {false, "", text};
}

std::vector<CompareOverride> parse_compare_overrides(const std::vector<std::string>& sets,
                                                     const std::vector<std::string>& pipelines) {
  std::vector<CompareOverride> out;
  for (const std::string& s : sets) {
    CompareOverride o = split_compare_override(s);
    if (o.targeted &&
        std::find(pipelines.begin(), pipelines.end(), o.pipeline) == pipelines.end()) {
      std::string names;
      for (const std::string& p : pipelines) names += (names.empty() ? "" : ", ") + p;
      throw std::invalid_argument("unknown pipeline '" + o.pipeline + "' in '" + s +
                                  "'; the pipelines are: " + names);
    }
    out.push_back(std::move(o));
  }
  return out;
}

bool reads_magnetometer(const std::string& config) {
  try {
    const ConfigPtr root = load_yaml_file(config);
    for (const std::string& name : nodes_of_type(root, "csv_source")) {
      const ConfigPtr params = root->get("nodes")->get(name)->get("params");
      const ConfigPtr outputs = params ? params->get("outputs") : nullptr;
      if (!outputs) continue;
      for (const auto& [port, spec] : outputs->map) {
        if (port.rfind("mag", 0) == 0) return true;
        const ConfigPtr columns = spec ? spec->get("columns") : nullptr;
        if (!columns) continue;
        for (const ConfigPtr& c : columns->items) {
          if (c && (c->scalar == "mx" || c->scalar == "my" || c->scalar == "mz")) return true;
        }
      }
    }
  } catch (const std::exception&) {
    // Unreadable config: its runs fail and say why; the sensors column does not matter then.
  }
  return false;
}

std::vector<std::string> compare_pipeline_names(const std::vector<std::string>& configs) {
  std::vector<std::string> names;
  std::map<std::string, int> seen;
  for (const std::string& c : configs) {
    const std::string stem = fs::path(c).stem().string();
    const int n = ++seen[stem];
    names.push_back(n == 1 ? stem : stem + "_" + std::to_string(n));
  }
  return names;
}

CompareRun prepare_compare_run(const std::string& config, const std::string& pipeline,
                               const std::string& recording_path, const std::string& out_dir,
                               bool magnetometer) {
  CompareRun run;
  run.pipeline = pipeline;
  run.config = config;
  run.recording_path = recording_path;
  run.recording = recording_name(recording_path);
  run.magnetometer = magnetometer;
  run.estimate_path =  // absolute, so that results.csv can be read from anywhere
      fs::absolute(fs::path(out_dir) / (run.pipeline + "__" + run.recording + ".csv")).string();
  try {
    run.groups = broad_groups(recording_path, run.recording);
  } catch (const std::exception& e) {
    run.error = e.what();
  }
  return run;
}

void run_compare(CompareRun& run, const std::vector<CompareOverride>& overrides,
                 const EvaluationOptions& options) {
  if (!run.error.empty()) return;
  const auto start = std::chrono::steady_clock::now();
  try {
    run.truth_path = fs::absolute(truth_path_for(run.recording_path)).string();
    std::unique_ptr<Graph> graph;
    {
      std::lock_guard<std::mutex> lock(build_mutex);
      const ConfigPtr root = load_yaml_file(run.config);
      GraphOptions graph_options;
      graph_options.overrides = {
          only_node(root, "csv_source", run.config) + ".path=" + yaml_quoted(run.recording_path),
          only_node(root, "csv_sink", run.config) + ".path=" + yaml_quoted(run.estimate_path)};
      const fs::path calibration =
          fs::path(run.recording_path).parent_path() / (run.recording + "_calibration.yaml");
      if (fs::exists(calibration)) {
        for (const std::string& model : nodes_of_type(root, "imu_model")) {
          graph_options.overrides.push_back(model +
                                            ".calibration=" + yaml_quoted(calibration.string()));
        }
      }
      for (const CompareOverride& o : overrides) {
        if (o.applies_to(run.pipeline)) graph_options.overrides.push_back(o.assignment);
      }
      graph = std::make_unique<Graph>(
          Graph::from_config(root, fs::absolute(run.config).parent_path().string(), graph_options));
    }
    graph->run();
    graph.reset();  // closes the sink's file before it is read
    run.result = evaluate_trial(run.estimate_path, run.truth_path, options);
    run.ok = true;
  } catch (const std::exception& e) {
    run.ok = false;
    run.error = e.what();
  }
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::string compare_ranking_text(const std::vector<CompareRank>& ranking) {
  return std::string("Ranking by ") + ranked_metric().title +
         " (degrees, mean over recordings):\n" + compare_ranking_table(ranking);
}

std::string write_compare_report(const std::vector<CompareRun>& runs,
                                 const std::vector<std::string>& pipelines,
                                 const std::string& out_dir, const ReportOptions& options) {
  const auto means = compare_means(runs, pipelines);
  const auto ranking = compare_ranking(runs, pipelines);
  const fs::path out(out_dir);
  fs::create_directories(out);
  write_file_atomically((out / "results.md").string(),
                        compare_markdown(runs, means, ranking, options));
  write_file_atomically((out / "results.csv").string(), compare_csv(runs, means));
  write_file_atomically((out / "results.json").string(), compare_json(runs, means, ranking));
  return compare_ranking_text(ranking);
}

}  // namespace fusegraph::eval
