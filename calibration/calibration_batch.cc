// Batch runs of a calibration job: logs in parallel, one summary table (DESIGN "Calibration").
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <exception>
#include <filesystem>
#include <mutex>
#include <sstream>
#include <thread>

#include "fusegraph/calibration/job.hpp"

namespace fusegraph::calib {
namespace {

std::string now_utc() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// A calibration that converts with the nominal gains (noise mode without a calibration file).
ImuCalibration nominal_calibration(const CalibrationJob& job) {
  ImuCalibration cal;
  auto fill = [](ImuSensorCalibration& s, const std::vector<int>& axes,
                 const std::vector<double>& nominal, const char* unit) {
    s.unit = unit;
    for (std::size_t j = 0; j < axes.size(); ++j) {
      ImuChannelCalibration c;
      c.name = "c" + std::to_string(j);
      c.axis = axes[j];
      c.gain = nominal.empty() ? 1.0 : std::abs(nominal[j]);
      s.channels.push_back(c);
    }
  };
  fill(cal.accelerometer, job.options.accel_axes, job.options.accel_nominal, "m/s^2");
  fill(cal.gyroscope, job.options.gyro_axes, job.options.gyro_nominal, "rad/s");
  return cal;
}

// Issue 14 item 6: the noise file from the same job. The longest static interval (the initial
// rest, as a rule) is converted with the calibration just made and Allan-fitted. A rest of
// seconds or minutes fixes the white noise; the bias instability and random walk need a far
// longer record, so below kLongRest they are written as 0 (not identified; the filters then keep
// their own defaults) and `mode: noise` on a long static log gives them.
ImuNoise noise_from_rest(const ImuLog& log, const CalibrationReport& report) {
  constexpr double kLongRest = 600.0;  // s
  const auto longest = std::max_element(
      report.static_spans.begin(), report.static_spans.end(),
      [](const Interval& a, const Interval& b) { return a.length() < b.length(); });
  if (longest == report.static_spans.end()) throw CalibrationError("noise: no static interval");
  ImuLog rest;
  rest.sample_rate = log.sample_rate;
  rest.sources = log.sources;
  rest.accel_names = log.accel_names;
  rest.gyro_names = log.gyro_names;
  rest.constant_temperature = log.constant_temperature;
  const auto slice = [&](const std::vector<double>& v) {
    return std::vector<double>(v.begin() + static_cast<long>(longest->begin),
                               v.begin() + static_cast<long>(longest->end));
  };
  rest.time = slice(log.time);
  for (const auto& ch : log.accel) rest.accel.push_back(slice(ch));
  for (const auto& ch : log.gyro) rest.gyro.push_back(slice(ch));
  if (!log.temperature.empty()) rest.temperature = slice(log.temperature);
  ImuNoise noise = identify_noise(rest, report.calibration);
  noise.imu = report.calibration.imu;
  if (static_cast<double>(longest->length()) / log.sample_rate < kLongRest) {
    if (noise.accelerometer) noise.accelerometer->bias_instability = 0.0;
    if (noise.accelerometer) noise.accelerometer->random_walk = 0.0;
    if (noise.gyroscope) {
      noise.gyroscope->bias_instability = 0.0;
      noise.gyroscope->rate_random_walk = 0.0;
      noise.gyroscope->drift_q = 0.0;
    }
  }
  return noise;
}

LogFigures figures_of(const CalibrationReport& rep) {
  LogFigures f;
  f.calibrated = true;
  f.intervals = rep.intervals;
  f.multiplier = rep.multiplier;
  f.accel_rms = rep.calibration.accelerometer.residual_rms;
  f.gyro_rms = rep.gyro_fit.residual_rms;
  f.thermal = !rep.calibration.accelerometer.channels.empty() &&
              rep.calibration.accelerometer.channels[0].thermal_identified;
  return f;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

LogOutcome calibrate_log(const CalibrationJob& job, const std::string& log_path) {
  LogOutcome out;
  out.log = log_path;
  out.imu = imu_name(job, log_path);
  const auto start = std::chrono::steady_clock::now();
  const std::filesystem::path folder(job.output);
  try {
    const ImuLog log = load_imu_log(log_path, job.columns);
    if (job.mode == CalibrationJob::Mode::kNoise) {
      ImuCalibration cal = job.calibration.empty() ? nominal_calibration(job)
                                                   : load_imu_calibration(job.calibration);
      cal.imu = out.imu;
      ImuNoise noise = identify_noise(log, cal);
      noise.created = now_utc();
      out.files.push_back({out.imu + ".noise.yaml", format_imu_noise(noise)});
      out.output = (folder / out.files.back().name).string();
      out.noise = std::move(noise);
    } else {
      CalibrationReport report = calibrate_imu(log, job.options);
      report.calibration.imu = out.imu;
      report.calibration.created = now_utc();
      out.files.push_back({out.imu + ".yaml", format_imu_calibration(report.calibration)});
      out.output = (folder / out.files.back().name).string();
      if (job.noise_from_rest) {
        ImuNoise noise = noise_from_rest(log, report);
        noise.created = report.calibration.created;
        out.files.push_back({out.imu + ".noise.yaml", format_imu_noise(noise)});
        out.noise_output = (folder / out.files.back().name).string();
        out.noise = std::move(noise);
      }
      out.figures = figures_of(report);
      for (const auto& d : report.dropped) {
        char note[96];
        std::snprintf(note, sizeof note, "not static, %.2f-%.2f s: ", d.begin_s, d.end_s);
        out.notes.push_back(note + d.reason);
      }
      out.model = report.calibration.model;
      out.warnings = report.calibration.warnings;
      for (const auto& m : out.model) out.notes.push_back("model: " + m);
      for (const auto& w : out.warnings) out.notes.push_back("warning: " + w);
      out.report = std::move(report);
    }
    out.parameters = summary_parameters(out);
  } catch (const std::exception& e) {
    out.error = e.what();
    out.output.clear();
    out.files.clear();
  }
  out.seconds = seconds_since(start);
  return out;
}

void write_log_files(const CalibrationJob& job, LogOutcome& outcome) {
  if (!outcome.ok()) return;
  const auto start = std::chrono::steady_clock::now();
  std::size_t written = 0;
  try {
    std::filesystem::create_directories(job.output);
    for (const OutputFile& f : outcome.files) {
      write_file_atomically((std::filesystem::path(job.output) / f.name).string(), f.text);
      ++written;
    }
  } catch (const std::exception& e) {
    outcome.error = e.what();
    outcome.output.clear();
    if (written == 0) outcome.noise_output.clear();  // as if it failed before naming it
    outcome.notes.clear();
    outcome.model.clear();
    outcome.warnings.clear();
  }
  outcome.seconds += seconds_since(start);
}

std::vector<LogOutcome> run_calibration_job(const CalibrationJob& job, int workers, bool progress) {
  std::vector<LogOutcome> outcomes(job.logs.size());
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex print;
  auto work = [&] {
    for (std::size_t i = next++; i < job.logs.size(); i = next++) {
      outcomes[i] = calibrate_log(job, job.logs[i]);
      write_log_files(job, outcomes[i]);
      const std::size_t d = ++done;
      if (progress) {
        std::lock_guard<std::mutex> lock(print);
        std::fprintf(stderr, "\rcalibrate: %zu/%zu logs", d, job.logs.size());
        std::fflush(stderr);
      }
    }
  };
  const int n = std::max(1, std::min<int>(workers, static_cast<int>(job.logs.size())));
  std::vector<std::thread> threads;
  for (int t = 1; t < n; ++t) threads.emplace_back(work);
  work();
  for (auto& t : threads) t.join();
  if (progress) std::fprintf(stderr, "\n");
  return outcomes;
}

std::string summary_table(const std::vector<LogOutcome>& outcomes) {
  std::ostringstream o;
  char line[512];
  std::snprintf(line, sizeof line, "%-24s %-6s %5s %4s %11s %11s %7s %7s  %s\n", "imu", "status",
                "poses", "m", "acc_rms", "gyr_dir_rms", "thermal", "time_s", "output / error");
  o << line;
  std::size_t failed = 0;
  for (const auto& r : outcomes) {
    if (!r.ok()) {
      ++failed;
      std::snprintf(line, sizeof line, "%-24s %-6s %5s %4s %11s %11s %7s %7.2f  %s\n",
                    r.imu.c_str(), "FAILED", "-", "-", "-", "-", "-", r.seconds, r.error.c_str());
    } else if (r.figures.calibrated) {
      const LogFigures& f = r.figures;
      std::snprintf(line, sizeof line, "%-24s %-6s %5zu %4g %11.2e %11.2e %7s %7.2f  %s\n",
                    r.imu.c_str(), "ok", f.intervals, f.multiplier, f.accel_rms, f.gyro_rms,
                    f.thermal ? "yes" : "fixed0", r.seconds, r.output.c_str());
    } else {
      std::snprintf(line, sizeof line, "%-24s %-6s %5s %4s %11s %11s %7s %7.2f  %s\n",
                    r.imu.c_str(), "ok", "-", "-", "-", "-", "-", r.seconds, r.output.c_str());
    }
    o << line;
  }
  o << outcomes.size() - failed << " of " << outcomes.size() << " logs done, " << failed
    << " failed\n";
  return o.str();
}

std::string batch_report_text(const std::vector<LogOutcome>& outcomes,
                              const std::vector<std::string>& summaries) {
  std::string out = summary_table(outcomes);
  out += "summary: " + summaries[0] + ", " + summaries[1] + "\n";
  for (const auto& r : outcomes) {
    if (!r.noise_output.empty()) out += r.imu + ": noise file " + r.noise_output + "\n";
    for (const auto& note : r.notes) out += r.imu + ": " + note + "\n";
  }
  return out;
}

}  // namespace fusegraph::calib
