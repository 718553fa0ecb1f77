// Batch calibration (calibration/: fusegraph/calibration/job.hpp): one log → an outcome dict with
// its files' contents (nothing written), outcomes → the batch's files, and the whole batch.
#include <filesystem>

#include "binding.hpp"
#include "fusegraph/calibration/job.hpp"

namespace fusegraph::python {
namespace {

namespace fs = std::filesystem;

py::dict outcome_dict(const calib::LogOutcome& r, bool with_files) {
  py::dict d;
  d["log"] = r.log;
  d["imu"] = r.imu;
  d["status"] = r.ok() ? "ok" : "failed";
  d["error"] = r.error;
  d["seconds"] = r.seconds;
  d["output"] = r.output;
  d["noise_output"] = r.noise_output;
  if (with_files) {
    py::dict files;
    for (const auto& f : r.files) files[py::str(f.name)] = py::bytes(f.text);
    d["files"] = files;
  }
  py::dict summary;
  if (r.ok()) {
    for (const auto& [name, value] : r.parameters) summary[py::str(name)] = value;
  }
  d["summary"] = summary;
  py::dict figures;
  figures["calibrated"] = r.figures.calibrated;
  figures["intervals"] = r.figures.intervals;
  figures["multiplier"] = r.figures.multiplier;
  figures["accel_rms"] = r.figures.accel_rms;
  figures["gyro_rms"] = r.figures.gyro_rms;
  figures["thermal"] = r.figures.thermal;
  d["figures"] = figures;
  d["model"] = r.model;
  d["warnings"] = r.warnings;
  d["notes"] = r.notes;
  return d;
}

template <typename T>
T get(const py::dict& d, const char* key, T fallback) {
  if (!d.contains(key) || d[key].is_none()) return fallback;
  return d[key].cast<T>();
}

calib::LogOutcome outcome_of(const py::dict& d) {
  calib::LogOutcome r;
  r.log = get<std::string>(d, "log", "");
  r.imu = get<std::string>(d, "imu", "");
  r.error = get<std::string>(d, "error", "");
  if (get<std::string>(d, "status", "ok") != "ok" && r.error.empty()) r.error = "failed";
  r.seconds = get<double>(d, "seconds", 0.0);
  r.output = get<std::string>(d, "output", "");
  r.noise_output = get<std::string>(d, "noise_output", "");
  if (d.contains("files") && !d["files"].is_none()) {
    for (const auto& [name, text] : d["files"].cast<py::dict>()) {
      const std::string contents = py::isinstance<py::bytes>(text)
                                       ? text.cast<std::string>()
                                       : py::str(text).cast<std::string>();
      r.files.push_back({py::str(name).cast<std::string>(), contents});
    }
  }
  if (d.contains("summary") && !d["summary"].is_none()) {
    for (const auto& [name, value] : d["summary"].cast<py::dict>()) {
      r.parameters.emplace_back(py::str(name).cast<std::string>(), value.cast<double>());
    }
  }
  if (d.contains("figures") && !d["figures"].is_none()) {
    const py::dict f = d["figures"].cast<py::dict>();
    r.figures.calibrated = get<bool>(f, "calibrated", false);
    r.figures.intervals = get<std::size_t>(f, "intervals", 0);
    r.figures.multiplier = get<double>(f, "multiplier", 0.0);
    r.figures.accel_rms = get<double>(f, "accel_rms", 0.0);
    r.figures.gyro_rms = get<double>(f, "gyro_rms", 0.0);
    r.figures.thermal = get<bool>(f, "thermal", false);
  }
  r.model = get<std::vector<std::string>>(d, "model", {});
  r.warnings = get<std::vector<std::string>>(d, "warnings", {});
  r.notes = get<std::vector<std::string>>(d, "notes", {});
  return r;
}

/// The job's log equal to `log` (as given, or the same file).
std::string job_log(const calib::CalibrationJob& job, const std::string& log) {
  for (const std::string& l : job.logs) {
    if (l == log) return l;
  }
  std::error_code ec;
  for (const std::string& l : job.logs) {
    if (fs::equivalent(l, log, ec)) return l;
  }
  std::string names;
  for (const std::string& l : job.logs) names += "\n  " + l;
  throw py::value_error(log + " is not a log of " + job.file + "; its logs are:" + names);
}

py::dict calibration_job(const std::string& path) {
  calib::CalibrationJob job;
  {
    py::gil_scoped_release release;
    job = calib::load_calibration_job(path);
  }
  std::vector<std::string> imus;
  for (const std::string& log : job.logs) imus.push_back(calib::imu_name(job, log));
  py::dict d;
  d["file"] = job.file;
  d["mode"] = job.mode == calib::CalibrationJob::Mode::kNoise ? "noise" : "calibrate";
  d["logs"] = job.logs;
  d["output"] = job.output;
  d["imu"] = imus;
  d["jobs"] = job.jobs;
  return d;
}

py::dict calibrate_log(const std::string& path, const std::string& log) {
  calib::LogOutcome r;
  {
    py::gil_scoped_release release;
    const calib::CalibrationJob job = calib::load_calibration_job(path);
    std::string found;
    {
      py::gil_scoped_acquire acquire;  // job_log may raise a Python error
      found = job_log(job, log);
    }
    r = calib::calibrate_log(job, found);
  }
  return outcome_dict(r, true);
}

std::string calibrate_report(const std::string& path, const py::list& outcomes) {
  std::vector<std::pair<std::string, calib::LogOutcome>> given;
  for (const py::handle& h : outcomes) {
    if (!py::isinstance<py::dict>(h)) throw py::type_error("calibrate_report: outcomes are dicts");
    calib::LogOutcome r = outcome_of(py::reinterpret_borrow<py::dict>(h));
    given.emplace_back(r.log, std::move(r));
  }
  py::gil_scoped_release release;
  const calib::CalibrationJob job = calib::load_calibration_job(path);
  std::vector<calib::LogOutcome> ordered;
  for (const std::string& log : job.logs) {
    const calib::LogOutcome* last = nullptr;  // the last one given wins (a retried task)
    for (const auto& [name, r] : given) {
      std::error_code ec;
      if (name == log || fs::equivalent(name, log, ec)) last = &r;
    }
    if (last == nullptr) {
      py::gil_scoped_acquire acquire;
      throw py::value_error("calibrate_report: no outcome for " + log + " of " + job.file);
    }
    ordered.push_back(*last);
    ordered.back().log = log;
    calib::write_log_files(job, ordered.back());
  }
  const auto summaries = calib::write_batch_summary(job, ordered);
  return calib::batch_report_text(ordered, summaries);
}

py::dict calibrate(const std::string& path, std::optional<int> jobs) {
  calib::CalibrationJob job;
  std::vector<calib::LogOutcome> outcomes;
  std::string text;
  {
    py::gil_scoped_release release;
    job = calib::load_calibration_job(path);
    outcomes = calib::run_calibration_job(job, jobs && *jobs > 0 ? *jobs : job.jobs, false);
    text = calib::batch_report_text(outcomes, calib::write_batch_summary(job, outcomes));
  }
  py::list logs;
  for (const auto& r : outcomes) logs.append(outcome_dict(r, false));
  py::dict d;
  d["logs"] = logs;
  d["text"] = text;
  d["summary_csv"] = (fs::path(job.output) / "summary.csv").string();
  d["summary_yaml"] = (fs::path(job.output) / "summary.yaml").string();
  return d;
}

}  // namespace

void bind_calibrate(py::module_& m) {
  m.def("calibration_job", &calibration_job, py::arg("job_path"),
        "A calibration job: logs (resolved, in order), output folder, imu names, jobs.");
  m.def("calibrate_log", &calibrate_log, py::arg("job_path"), py::arg("log"),
        "Calibrates one log of the job in memory; returns its outcome with the files' bytes.");
  m.def("calibrate_report", &calibrate_report, py::arg("job_path"), py::arg("outcomes"),
        "Writes the outcomes' files and summary.csv/yaml as the batch does; returns its text.");
  m.def("calibrate", &calibrate, py::arg("job"), py::arg("jobs") = py::none(),
        "The batch calibration, as `fusegraph calibrate JOB`.");
}

}  // namespace fusegraph::python
