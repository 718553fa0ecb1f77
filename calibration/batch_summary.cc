// The batch summary of a calibration job (issue 14 item 6): summary.csv and summary.yaml in the
// job's output folder, per log and across logs (fusegraph/calibration/job.hpp).
#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>
#include <utility>

#include "fusegraph/calibration/job.hpp"

namespace fusegraph::calib {
namespace {

using Parameters = std::vector<std::pair<std::string, double>>;  // in file order

void add_sensor(Parameters& out, const char* sensor, const ImuSensorCalibration& s) {
  if (!s.present()) return;
  for (const ImuChannelCalibration& c : s.channels) {
    const std::string prefix = std::string(sensor) + "." + c.name + ".";
    out.emplace_back(prefix + "gain", c.gain);
    out.emplace_back(prefix + "offset", c.offset);
    out.emplace_back(prefix + "thermal", c.thermal);
    out.emplace_back(prefix + "noise_std", c.noise_std);
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      out.emplace_back(
          std::string(sensor) + ".misalignment." + std::to_string(i) + std::to_string(j),
          s.misalignment(i, j));
    }
  }
  out.emplace_back(std::string(sensor) + ".residual_rms", s.residual_rms);
}

}  // namespace

/// The numbers a log produced, named "<sensor>.<channel>.<parameter>" (calibrate mode) or
/// "<sensor>.<figure>" (noise mode); empty for a failed log.
Parameters summary_parameters(const LogOutcome& r) {
  Parameters out;
  if (!r.ok()) return out;
  if (r.report) {
    add_sensor(out, "accelerometer", r.report->calibration.accelerometer);
    add_sensor(out, "gyroscope", r.report->calibration.gyroscope);
  }
  if (r.noise) {
    if (const auto& a = r.noise->accelerometer) {
      out.emplace_back("accelerometer.white_noise_density", a->white_noise_density);
      out.emplace_back("accelerometer.sigma_per_sample", a->sigma_per_sample);
      out.emplace_back("accelerometer.bias_instability", a->bias_instability);
      out.emplace_back("accelerometer.random_walk", a->random_walk);
    }
    if (const auto& g = r.noise->gyroscope) {
      out.emplace_back("gyroscope.white_noise_density", g->white_noise_density);
      out.emplace_back("gyroscope.sigma_per_sample", g->sigma_per_sample);
      out.emplace_back("gyroscope.bias_instability", g->bias_instability);
      out.emplace_back("gyroscope.rate_random_walk", g->rate_random_walk);
    }
  }
  return out;
}

namespace {

/// The shortest text that reads back to the same double ("" for NaN: a missing cell).
std::string number(double v) {
  if (!std::isfinite(v)) return "";
  char text[32];
  const auto end = std::to_chars(text, text + sizeof text, v).ptr;
  return std::string(text, end);
}

std::string yaml_number(double v) { return std::isfinite(v) ? number(v) : ".nan"; }

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string csv_cell(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

}  // namespace

BatchSummary summarize_batch(const std::vector<LogOutcome>& outcomes) {
  BatchSummary s;
  std::map<std::string, std::size_t> column;
  std::vector<Parameters> per_log;
  for (const LogOutcome& r : outcomes) {
    per_log.push_back(r.ok() ? r.parameters : Parameters{});
    for (const auto& [name, value] : per_log.back()) {
      if (column.emplace(name, s.parameters.size()).second) s.parameters.push_back(name);
    }
  }
  const std::size_t n = s.parameters.size();
  s.values.assign(outcomes.size(), std::vector<double>(n, std::nan("")));
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    for (const auto& [name, value] : per_log[i]) s.values[i][column[name]] = value;
  }
  // Mean and sample standard deviation (n − 1) over the logs that have the parameter.
  s.mean.assign(n, std::nan(""));
  s.std.assign(n, std::nan(""));
  s.count.assign(n, 0);
  for (std::size_t j = 0; j < n; ++j) {
    double sum = 0.0;
    for (const auto& row : s.values) {
      if (std::isfinite(row[j])) {
        sum += row[j];
        ++s.count[j];
      }
    }
    if (s.count[j] == 0) continue;
    s.mean[j] = sum / static_cast<double>(s.count[j]);
    if (s.count[j] < 2) continue;
    double squares = 0.0;
    for (const auto& row : s.values) {
      if (std::isfinite(row[j])) squares += (row[j] - s.mean[j]) * (row[j] - s.mean[j]);
    }
    s.std[j] = std::sqrt(squares / static_cast<double>(s.count[j] - 1));
  }
  return s;
}

std::vector<std::string> write_batch_summary(const CalibrationJob& job,
                                             const std::vector<LogOutcome>& outcomes) {
  const BatchSummary s = summarize_batch(outcomes);
  std::ostringstream csv;
  csv << "imu,log,status";
  for (const auto& p : s.parameters) csv << ',' << csv_cell(p);
  csv << '\n';
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    const LogOutcome& r = outcomes[i];
    csv << csv_cell(r.imu) << ',' << csv_cell(r.log) << ',' << (r.ok() ? "ok" : "failed");
    for (double v : s.values[i]) csv << ',' << number(v);
    csv << '\n';
  }
  for (const auto& [label, row] : {std::pair{"mean", &s.mean}, std::pair{"std", &s.std}}) {
    csv << label << ",,";
    for (double v : *row) csv << ',' << number(v);
    csv << '\n';
  }

  std::ostringstream yaml;
  yaml << "# Batch summary of " << job.file << " (fusegraph calibrate): per log, then the mean\n"
       << "# and the sample standard deviation (n - 1) of each parameter over the logs that\n"
       << "# succeeded. Units as in each log's calibration file (raw units per SI unit).\n"
       << "format: fusegraph-calibration-summary\nversion: 1\nlogs:\n";
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    const LogOutcome& r = outcomes[i];
    yaml << "  - imu: " << quoted(r.imu) << "\n    log: " << quoted(r.log)
         << "\n    status: " << (r.ok() ? "ok" : "failed") << '\n';
    if (!r.ok()) {
      yaml << "    error: " << quoted(r.error) << '\n';
      continue;
    }
    yaml << "    output: " << quoted(r.output) << '\n';
    if (!r.noise_output.empty()) yaml << "    noise_output: " << quoted(r.noise_output) << '\n';
    // How the model was chosen, and the weakly determined parameters.
    for (const auto& [key, lines] :
         {std::pair{"model", &r.model}, std::pair{"warnings", &r.warnings}}) {
      if (lines->empty()) continue;
      yaml << "    " << key << ":\n";
      for (const std::string& line : *lines) yaml << "      - " << quoted(line) << '\n';
    }
    yaml << "    parameters:\n";
    for (std::size_t j = 0; j < s.parameters.size(); ++j) {
      if (std::isfinite(s.values[i][j])) {
        yaml << "      " << s.parameters[j] << ": " << yaml_number(s.values[i][j]) << '\n';
      }
    }
  }
  yaml << "across_logs:\n";
  for (std::size_t j = 0; j < s.parameters.size(); ++j) {
    yaml << "  " << s.parameters[j] << ": {mean: " << yaml_number(s.mean[j])
         << ", std: " << yaml_number(s.std[j]) << ", logs: " << s.count[j] << "}\n";
  }
  const std::filesystem::path folder(job.output);
  std::filesystem::create_directories(folder);
  const std::string csv_path = (folder / "summary.csv").string();
  const std::string yaml_path = (folder / "summary.yaml").string();
  write_file_atomically(csv_path, csv.str());
  write_file_atomically(yaml_path, yaml.str());
  return {csv_path, yaml_path};
}

}  // namespace fusegraph::calib
