// compare and evaluate (framework/evaluate: fusegraph/eval/compare.hpp, trial.hpp): the building
// blocks of a batch compare (one run → one results.csv row as a dict; rows → the report) and
// evaluate().
#include "fusegraph/eval/compare.hpp"

#include <cmath>
#include <filesystem>
#include <limits>

#include "binding.hpp"

namespace fusegraph::python {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::int64_t scored(const eval::TrialResult& r) { return r.counted - r.missing_estimate; }

/// The results.csv row of a run: results.csv's columns as keys (numbers float, None missing).
py::dict run_row(const eval::CompareRun& r) {
  py::dict d;
  d["pipeline"] = r.pipeline;
  d["recording"] = r.recording;
  d["status"] = r.ok ? "ok" : "failed";
  const auto count = [&](std::int64_t v) -> py::object {
    return r.ok ? py::object(py::float_(static_cast<double>(v))) : py::object(py::none());
  };
  d["samples"] = count(scored(r.result));
  d["missing_estimate"] = count(r.result.missing_estimate);
  d["unmatched_rows"] = count(r.result.unmatched_rows);
  const auto& metrics = eval::compare_metrics();
  for (std::size_t i = 0; i < metrics.size(); ++i) {
    d[py::str(metrics[i].title)] =
        r.ok ? number_or_none(eval::compare_value(r, i)) : py::object(py::none());
  }
  d["config"] = r.config;
  d["estimate"] = r.ok ? r.estimate_path : std::string();
  d["truth"] = r.truth_path;
  d["seconds"] = r.seconds;
  d["error"] = r.error;
  d["sensors"] = r.magnetometer ? "9D" : "6D";
  return d;
}

double number_of(const py::dict& row, const char* key) {
  if (!row.contains(key)) return kNaN;
  const py::object v = row[key];
  if (v.is_none()) return kNaN;
  return v.cast<double>();
}

std::string text_of(const py::dict& row, const char* key, bool required = false) {
  if (!row.contains(key) || row[key].is_none()) {
    if (required) throw py::value_error(std::string("compare_report: a row has no '") + key + "'");
    return {};
  }
  const py::object v = row[key];
  if (py::isinstance<py::float_>(v)) return {};  // pandas' NaN for an empty cell
  return py::str(v).cast<std::string>();
}

/// A results row (as run_row makes it) back into a run, enough for the report writers.
eval::CompareRun run_of(const py::dict& row) {
  eval::CompareRun r;
  r.pipeline = text_of(row, "pipeline", true);
  r.recording = text_of(row, "recording", true);
  const std::string status = text_of(row, "status", true);
  if (status != "ok" && status != "failed") {
    throw py::value_error("compare_report: status '" + status +
                          "' (expected ok or failed) in the "
                          "row of " +
                          r.pipeline + " on " + r.recording);
  }
  r.ok = status == "ok";
  r.config = text_of(row, "config");
  r.estimate_path = text_of(row, "estimate");
  r.truth_path = text_of(row, "truth");
  r.error = text_of(row, "error");
  r.magnetometer = text_of(row, "sensors") == "9D";
  r.seconds = number_of(row, "seconds");
  const auto count = [&](const char* key) {
    const double v = number_of(row, key);
    return std::isfinite(v) ? static_cast<std::int64_t>(v) : std::int64_t{0};
  };
  r.result.missing_estimate = count("missing_estimate");
  r.result.unmatched_rows = count("unmatched_rows");
  r.result.counted = count("samples") + r.result.missing_estimate;
  for (const auto& m : eval::compare_metrics()) r.values.push_back(number_of(row, m.title));
  return r;
}

/// The groups of a rebuilt run: trials.json beside its truth file (a BROAD recording is its own
/// truth; a simulator's truth lies beside its log), as compare read them for the recording.
void read_groups(eval::CompareRun& r) {
  if (!r.ok || r.truth_path.empty()) return;
  try {
    r.groups = eval::broad_groups(r.truth_path, r.recording);
  } catch (const std::exception&) {
    // The run was made, so compare could read them; a file gone since then has no groups.
  }
}

std::string compare_report(const py::list& rows, const std::string& out_dir, bool yaw,
                           const std::optional<std::vector<std::string>>& pipelines_given,
                           const std::optional<std::vector<std::string>>& recordings_given) {
  std::vector<eval::CompareRun> runs;
  for (const py::handle& h : rows) {
    if (!py::isinstance<py::dict>(h)) throw py::type_error("compare_report: rows must be dicts");
    runs.push_back(run_of(py::reinterpret_borrow<py::dict>(h)));
  }
  py::gil_scoped_release release;
  std::vector<std::string> pipelines = pipelines_given.value_or(std::vector<std::string>{});
  std::vector<std::string> recordings;
  for (const std::string& rec : recordings_given.value_or(std::vector<std::string>{})) {
    recordings.push_back(eval::recording_name(rec));
  }
  const auto index = [](std::vector<std::string>& order, const std::string& name) {
    const auto it = std::find(order.begin(), order.end(), name);
    if (it != order.end()) return static_cast<std::size_t>(it - order.begin());
    order.push_back(name);
    return order.size() - 1;
  };
  std::vector<std::pair<std::pair<std::size_t, std::size_t>, std::size_t>> keys;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    keys.push_back({{index(pipelines, runs[k].pipeline), index(recordings, runs[k].recording)}, k});
  }
  std::stable_sort(keys.begin(), keys.end());
  std::vector<eval::CompareRun> sorted;
  for (const auto& key : keys) {
    sorted.push_back(std::move(runs[key.second]));
    read_groups(sorted.back());
  }
  // Pipelines without a row have no line in the ranking, as in a compare that never ran them.
  std::vector<std::string> present;
  for (const std::string& p : pipelines) {
    if (std::any_of(sorted.begin(), sorted.end(),
                    [&](const eval::CompareRun& r) { return r.pipeline == p; })) {
      present.push_back(p);
    }
  }
  eval::ReportOptions options;
  options.yaw = yaw;
  return eval::write_compare_report(sorted, present, out_dir, options);
}

py::dict compare_run(const std::string& config, const std::string& recording,
                     const std::string& pipeline, const std::vector<std::string>& overrides,
                     const std::string& out_dir, std::optional<int> nis_dof) {
  if (nis_dof && (*nis_dof < 1 || *nis_dof > 100)) {
    throw py::value_error("nis_dof must be in 1..100, not " + std::to_string(*nis_dof));
  }
  eval::CompareRun run;
  {
    py::gil_scoped_release release;
    std::vector<eval::CompareOverride> parsed;
    parsed.reserve(overrides.size());
    for (const std::string& o : overrides) parsed.push_back(eval::split_compare_override(o));
    eval::EvaluationOptions options;
    if (nis_dof) options.nis_dof = *nis_dof;
    fs::create_directories(out_dir);
    run = eval::prepare_compare_run(config, pipeline, recording, out_dir,
                                    eval::reads_magnetometer(config));
    eval::run_compare(run, parsed, options);
  }
  return run_row(run);
}

py::dict evaluate(const std::string& estimate, const std::string& truth,
                  const eval::EstimateColumns& columns, int nis_dof, double confidence,
                  double time_tolerance) {
  eval::TrialResult r;
  {
    py::gil_scoped_release release;
    eval::EvaluationOptions options;
    options.columns = columns;
    options.nis_dof = nis_dof;
    options.confidence = confidence;
    options.time_tolerance = time_tolerance;
    r = eval::evaluate_trial(estimate, truth, options);
  }
  py::dict d;
  for (const auto& m : eval::metrics()) d[py::str(m.title)] = number_or_none(m.value(r));
  return d;
}

}  // namespace

void bind_compare(py::module_& m) {
  m.def("compare_pipeline_names", &eval::compare_pipeline_names, py::arg("configs"),
        "The pipeline names compare gives: file stems, with _2, _3 on repeats.");
  m.def(
      "find_recordings",
      [](const std::vector<std::string>& data) {
        py::gil_scoped_release release;
        return eval::find_recordings(data);
      },
      py::arg("data"), "Files and folders expanded into recordings as compare does.");
  m.def("compare_run", &compare_run, py::arg("config"), py::arg("recording"), py::kw_only(),
        py::arg("pipeline"), py::arg("overrides") = std::vector<std::string>{}, py::arg("out_dir"),
        py::arg("nis_dof") = py::none(),
        "One pipeline on one recording, as compare runs it; returns its results.csv row.");
  m.def("compare_report", &compare_report, py::arg("rows"), py::arg("out_dir"), py::kw_only(),
        py::arg("yaw") = false, py::arg("pipelines") = py::none(),
        py::arg("recordings") = py::none(),
        "Writes results.md/csv/json from run rows; returns the ranking text compare prints.");
  m.def(
      "check_compare_overrides",
      [](const std::vector<std::string>& overrides, const std::vector<std::string>& pipelines) {
        eval::parse_compare_overrides(overrides, pipelines);
      },
      py::arg("overrides"), py::arg("pipelines"),
      "Raises ValueError when an override names a pipeline that is not compared.");
  m.def("compare_columns", [] {
    std::vector<std::string> c{"pipeline", "recording",        "status",
                               "samples",  "missing_estimate", "unmatched_rows"};
    for (const auto& metric : eval::compare_metrics()) c.emplace_back(metric.title);
    for (const char* k : {"config", "estimate", "truth", "seconds", "error", "sensors"}) {
      c.emplace_back(k);
    }
    return c;
  });
  m.def(
      "evaluate",
      [](const std::string& estimate, const std::string& truth, const std::string& quaternion,
         const std::string& euler, const std::string& qri, const std::string& nis,
         const std::string& nis_gate, int nis_dof, double confidence, double time_tolerance) {
        return evaluate(estimate, truth, {quaternion, euler, qri, nis, nis_gate}, nis_dof,
                        confidence, time_tolerance);
      },
      py::arg("estimate_csv"), py::arg("truth_csv"), py::kw_only(), py::arg("quaternion") = "",
      py::arg("euler") = "", py::arg("qri") = "", py::arg("nis") = "", py::arg("nis_gate") = "",
      py::arg("nis_dof") = 2, py::arg("confidence") = 0.95, py::arg("time_tolerance") = 1e-6,
      "Scores an estimate against the truth; the metrics of `fusegraph evaluate --report`.");
}

}  // namespace fusegraph::python
