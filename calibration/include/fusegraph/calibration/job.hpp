// A calibration job (`fusegraph calibrate JOB.yaml`), documented in calibration/README.md.
// Parsed with the framework's strict Params: unknown keys, wrong types and bad values are
// errors naming the job file, line and key; relative paths are relative to the job file.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "fusegraph/calibration/calibration.hpp"

namespace fusegraph::calib {

struct CalibrationJob {
  enum class Mode { kCalibrate, kNoise };
  Mode mode = Mode::kCalibrate;
  std::string file;               // the job file
  std::string imu;                // name; empty: each log's file stem
  std::vector<std::string> logs;  // resolved (globs expanded), in order
  std::string output;             // folder
  LogColumns columns;
  CalibrationOptions options;
  std::string calibration;       // noise mode: calibration file to convert with (optional)
  bool noise_from_rest = false;  // calibrate mode: the noise file too, from the longest rest
  int jobs = 2;                  // parallel workers
};

/// Reads a job file. Throws ConfigError (file:line: key: message); a glob that matches nothing
/// is an error too.
CalibrationJob load_calibration_job(const std::string& path);

/// The name of the IMU calibrated from `log` ("<imu>" for one log, else "<imu>_<stem>" or the
/// log's file stem).
std::string imu_name(const CalibrationJob& job, const std::string& log);

/// A file that a log's calibration writes into the job's output folder: its name there and its
/// contents.
struct OutputFile {
  std::string name;
  std::string text;
};

/// The figures of a calibrated log in summary_table() (from its CalibrationReport).
struct LogFigures {
  bool calibrated = false;  // calibrate mode (else: noise mode, or failed)
  std::size_t intervals = 0;
  double multiplier = 0.0;
  double accel_rms = 0.0, gyro_rms = 0.0;
  bool thermal = false;
};

/// What happened to one log of a batch.
struct LogOutcome {
  std::string log;
  std::string imu;
  std::string output;        // file written (empty on failure)
  std::string noise_output;  // calibrate mode with noise_from_rest: the noise file written
  std::string error;         // empty on success
  double seconds = 0.0;
  std::optional<CalibrationReport> report;  // calibrate mode
  std::optional<ImuNoise> noise;            // noise mode
  /// What the batch writes for this log (output, then noise_output), and what the summary and
  /// the table show of it: enough to write the batch's files without `report` and `noise`, so
  /// that an outcome can be made on one machine and written on another (the Python package).
  std::vector<OutputFile> files;
  std::vector<std::pair<std::string, double>> parameters;  // summarize_batch's, in file order
  LogFigures figures;
  std::vector<std::string> model;  // the model chosen, "terms: reason" (README "Model selection")
  std::vector<std::string> warnings;  // the weakly determined parameters, by name
  // What the static detection refused ("not static, ..."), then the model ("model: ...") and
  // the warnings ("warning: ..."), one line each: what the CLI prints after the table.
  std::vector<std::string> notes;
  bool ok() const { return error.empty(); }
};

/// Calibrates one log of the job as the batch does, in memory: `files` holds what would be
/// written (nothing is). Never throws: a failing log has `error`.
LogOutcome calibrate_log(const CalibrationJob& job, const std::string& log);
/// Writes an outcome's files into the job's output folder (created), atomically; a failure to
/// write becomes the outcome's error. Adds the time it took to `seconds`.
void write_log_files(const CalibrationJob& job, LogOutcome& outcome);

/// Runs every log of the job on `workers` threads (calibrate_log, then write_log_files; a failing
/// log is recorded, the others go on). With `progress`, a one-line counter is redrawn on stderr.
std::vector<LogOutcome> run_calibration_job(const CalibrationJob& job, int workers, bool progress);

/// One table: log, status, intervals, m, residuals, thermal, time (or the error).
std::string summary_table(const std::vector<LogOutcome>& outcomes);

/// Every number of a batch, per log and across logs. A parameter is named
/// "<sensor>.<channel>.<gain|offset|thermal|noise_std>", "<sensor>.misalignment.<ij>" or
/// "<sensor>.residual_rms" (calibrate mode), "<sensor>.<noise figure>" (noise mode).
struct BatchSummary {
  std::vector<std::string> parameters;      // in the order the logs first give them
  std::vector<std::vector<double>> values;  // [log][parameter]; NaN: failed or not given
  std::vector<double> mean, std;  // over the logs that have it; std: n − 1, NaN if n < 2
  std::vector<int> count;         // logs per parameter
};
BatchSummary summarize_batch(const std::vector<LogOutcome>& outcomes);
/// The numbers of one log for the summary, from its report and noise, in file order (what
/// calibrate_log stores in `parameters`); empty for a failed log.
std::vector<std::pair<std::string, double>> summary_parameters(const LogOutcome& outcome);

/// Writes summary.csv (a row per log, then rows `mean` and `std`) and summary.yaml (per log and
/// `across_logs`) into the job's output folder, atomically; returns their paths.
std::vector<std::string> write_batch_summary(const CalibrationJob& job,
                                             const std::vector<LogOutcome>& outcomes);

/// What `fusegraph calibrate` prints on stdout after a batch: summary_table(), the summary files
/// (`summaries`, from write_batch_summary), each log's noise file and its notes.
std::string batch_report_text(const std::vector<LogOutcome>& outcomes,
                              const std::vector<std::string>& summaries);

}  // namespace fusegraph::calib
