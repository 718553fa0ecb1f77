// Writes a scenario's raw log, ground truth and true channel model (scenario.hpp).
#include <algorithm>
#include <array>
#include <filesystem>
#include <limits>

#include "fusegraph/io/csv.hpp"
#include "fusegraph/io/imu_calibration.hpp"
#include "fusegraph/math/rotation.hpp"
#include "fusegraph/sim/scenario.hpp"

namespace fusegraph::sim {
namespace {

ImuSensorCalibration sensor_truth(const ChannelSet& c, std::string unit, double noise_std) {
  ImuSensorCalibration s;
  s.unit = std::move(unit);
  for (int j = 0; j < c.size(); ++j) {
    ImuChannelCalibration ch;
    ch.name = c.names[static_cast<std::size_t>(j)];
    ch.axis = c.axis[static_cast<std::size_t>(j)];
    ch.gain = c.gain(j);
    ch.offset = c.offset(j);
    ch.thermal = c.thermal(j);
    ch.thermal_identified = true;
    ch.noise_std = noise_std * c.gain(j);  // quasi-static level, raw units
    s.channels.push_back(ch);
  }
  return s;
}

}  // namespace

SimulationResult simulate_to_files(const Scenario& scenario, const std::string& out_dir) {
  namespace fs = std::filesystem;
  const std::unique_ptr<Trajectory> trajectory = make_trajectory(scenario);
  ImuSynthesizer imu(*trajectory, scenario.errors, scenario.channels, scenario.seed);
  const ChannelModel& ch = scenario.channels;

  SimulationResult result;
  const fs::path dir(out_dir.empty() ? "." : out_dir);
  result.raw_path = (dir / (scenario.name + ".csv")).string();
  result.truth_path = (dir / (scenario.name + "_truth.csv")).string();
  result.calibration_path = (dir / (scenario.name + "_calibration.yaml")).string();

  std::vector<std::string> raw_header{"t"};
  for (const auto& n : ch.gyro.names) raw_header.push_back(n);
  for (const auto& n : ch.accel.names) raw_header.push_back(n);
  raw_header.push_back("temp");
  const std::vector<std::string> truth_header{
      "t",      "qw",           "qx",   "qy", "qz", "roll", "pitch", "yaw", "bias_x", "bias_y",
      "bias_z", "quasi_static", "temp", "wx", "wy", "wz",   "fx",    "fy",  "fz"};
  CsvWriter raw(result.raw_path, raw_header);
  CsvWriter truth(result.truth_path, truth_header);

  std::vector<double> raw_row(raw_header.size());
  std::array<double, 19> truth_row{};
  ImuSample s;
  std::int64_t quasi_static = 0;
  result.temperature_min = std::numeric_limits<double>::infinity();
  result.temperature_max = -std::numeric_limits<double>::infinity();
  while (imu.next(s)) {
    std::size_t i = 0;
    raw_row[i++] = s.t;
    for (int j = 0; j < s.gyro_raw.size(); ++j) raw_row[i++] = s.gyro_raw(j);
    for (int j = 0; j < s.accel_raw.size(); ++j) raw_row[i++] = s.accel_raw(j);
    raw_row[i++] = s.temperature;
    raw.write_row(raw_row);

    const Eigen::Vector4d q = rotation::to_wxyz(s.orientation);
    const Eigen::Vector3d e = rotation::quaternion_to_euler(s.orientation);
    truth_row = {s.t,
                 q(0),
                 q(1),
                 q(2),
                 q(3),
                 e(0),
                 e(1),
                 e(2),
                 s.gyro_bias(0),
                 s.gyro_bias(1),
                 s.gyro_bias(2),
                 s.quasi_static ? 1.0 : 0.0,
                 s.temperature,
                 s.body_rate(0),
                 s.body_rate(1),
                 s.body_rate(2),
                 s.specific_force(0),
                 s.specific_force(1),
                 s.specific_force(2)};
    truth.write_row(truth_row);
    quasi_static += s.quasi_static ? 1 : 0;
    result.temperature_min = std::min(result.temperature_min, s.temperature);
    result.temperature_max = std::max(result.temperature_max, s.temperature);
    ++result.samples;
  }

  ImuCalibration cal;
  cal.imu = scenario.name;
  cal.sources = {scenario.name + ".csv"};  // beside it; no folder, for reproducibility
  // No `created` stamp: the same scenario and seed give byte-identical files.
  cal.temperature_reference = ch.reference_temperature;
  cal.temperature_min = result.temperature_min;
  cal.temperature_max = result.temperature_max;
  cal.accelerometer = sensor_truth(ch.accel, "m/s^2", scenario.errors.accel_noise_std);
  cal.gyroscope = sensor_truth(ch.gyro, "rad/s", scenario.errors.gyro_noise_std);

  raw.commit();
  truth.commit();
  save_imu_calibration(cal, result.calibration_path);
  result.duration = static_cast<double>(result.samples) / scenario.errors.sample_rate;
  result.quasi_static_fraction =
      result.samples > 0 ? static_cast<double>(quasi_static) / result.samples : 0.0;
  return result;
}

}  // namespace fusegraph::sim
