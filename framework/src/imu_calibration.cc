// IMU calibration file: parse (strict), format, atomic save, and the per-sample conversion
// (ALGORITHM §2.2, §2.3). The noise file lives in imu_noise.cc.
#include "fusegraph/imu_calibration.hpp"

#include <Eigen/LU>
#include <cmath>
#include <set>
#include <sstream>

#include "strict_map.hpp"

namespace fusegraph {
namespace {

using detail::StrictMap;
using detail::yaml_number;
using detail::yaml_quote;

void check_format(const StrictMap& root, const char* format, int version) {
  const std::string f = root.text("format");
  if (f != format) {
    root.fail("format", "expected '" + std::string(format) + "', got '" + f + "'");
  }
  const long v = root.integer("version");
  if (v != version) {
    root.fail("version", "unsupported version " + std::to_string(v) + " (this build reads " +
                             std::to_string(version) + ")");
  }
}

double nonnegative(const StrictMap& m, std::string_view key) {
  const std::optional<double> v = m.optional_number(key);
  if (v && *v < 0.0) m.fail(key, "must be >= 0");
  return v.value_or(0.0);
}

ImuChannelCalibration parse_channel(const ConfigPtr& node, const std::string& scope) {
  const StrictMap m(node, scope);
  ImuChannelCalibration c;
  c.name = m.text("name");
  if (c.name.empty()) m.fail("name", "must not be empty");
  const long axis = m.integer("axis");
  if (axis < 0 || axis > 2) m.fail("axis", "must be 0, 1 or 2 (body x, y, z)");
  c.axis = static_cast<int>(axis);
  c.gain = m.number("gain");
  if (!(c.gain > 0.0)) m.fail("gain", "must be > 0 (a flipped axis goes into the misalignment)");
  c.gain_std = nonnegative(m, "gain_std");
  c.offset = m.number("offset");
  c.offset_std = nonnegative(m, "offset_std");
  c.thermal = m.optional_number("thermal").value_or(0.0);
  c.thermal_std = nonnegative(m, "thermal_std");
  c.thermal_identified = m.boolean("thermal_identified", false);
  c.noise_std = nonnegative(m, "noise_std");
  m.finish();
  return c;
}

ImuSensorCalibration parse_sensor(const StrictMap& m) {
  ImuSensorCalibration s;
  s.unit = m.text("unit");
  std::set<std::string> names;
  bool axis_seen[3] = {false, false, false};
  for (const auto& [node, scope] : m.list("channels")) {
    ImuChannelCalibration c = parse_channel(node, scope);
    if (!names.insert(c.name).second) {
      throw ConfigError(node->where, scope + ".name", "duplicate channel name '" + c.name + "'");
    }
    axis_seen[c.axis] = true;
    s.channels.push_back(std::move(c));
  }
  for (int a = 0; a < 3; ++a) {
    if (!axis_seen[a]) m.fail("channels", "no channel measures body axis " + std::to_string(a));
  }
  if (const auto t = m.matrix3("misalignment")) {
    if (std::fabs(t->determinant()) < 1e-6) m.fail("misalignment", "must be invertible");
    s.misalignment = *t;
  }
  s.residual_rms = nonnegative(m, "residual_rms");
  m.finish();
  return s;
}

void write_sensor(std::ostringstream& o, const char* key, const ImuSensorCalibration& s) {
  if (!s.present()) return;
  o << key << ":\n  unit: " << yaml_quote(s.unit) << "\n  channels:\n";
  for (const auto& c : s.channels) {
    o << "    - {name: " << yaml_quote(c.name) << ", axis: " << c.axis
      << ", gain: " << yaml_number(c.gain) << ", gain_std: " << yaml_number(c.gain_std)
      << ",\n       offset: " << yaml_number(c.offset)
      << ", offset_std: " << yaml_number(c.offset_std)
      << ",\n       thermal: " << yaml_number(c.thermal)
      << ", thermal_std: " << yaml_number(c.thermal_std)
      << ", thermal_identified: " << (c.thermal_identified ? "true" : "false")
      << ",\n       noise_std: " << yaml_number(c.noise_std) << "}\n";
  }
  o << "  misalignment: [";
  for (int r = 0; r < 3; ++r) {
    o << (r ? ", [" : "[");
    for (int col = 0; col < 3; ++col) o << (col ? ", " : "") << yaml_number(s.misalignment(r, col));
    o << "]";
  }
  o << "]\n  residual_rms: " << yaml_number(s.residual_rms) << "\n";
}

}  // namespace

ImuCalibration parse_imu_calibration(const ConfigPtr& root_node) {
  const StrictMap root(root_node, "");
  check_format(root, kImuCalibrationFormat, kImuCalibrationVersion);
  ImuCalibration cal;
  cal.imu = root.text("imu");
  cal.sources = root.texts("source");
  cal.created = root.optional_text("created");
  if (root.has("temperature")) {
    const StrictMap t = root.child("temperature");
    cal.temperature_reference = t.optional_number("reference").value_or(25.0);
    cal.temperature_min = t.optional_number("min");
    cal.temperature_max = t.optional_number("max");
    if (cal.temperature_min && cal.temperature_max && *cal.temperature_min > *cal.temperature_max) {
      t.fail("min", "must be <= max");
    }
    t.finish();
  }
  root.allow("temperature");
  if (root.has("accelerometer")) cal.accelerometer = parse_sensor(root.child("accelerometer"));
  if (root.has("gyroscope")) cal.gyroscope = parse_sensor(root.child("gyroscope"));
  root.allow("accelerometer");
  root.allow("gyroscope");
  if (!cal.accelerometer.present() && !cal.gyroscope.present()) {
    throw ConfigError(root.where(), "accelerometer",
                      "missing required key: at least one of accelerometer, gyroscope");
  }
  root.finish();
  return cal;
}

ImuCalibration load_imu_calibration(const std::string& path) {
  return parse_imu_calibration(load_yaml_file(path));
}

std::string format_imu_calibration(const ImuCalibration& cal) {
  std::ostringstream o;
  o << "# IMU calibration (ALGORITHM §2.2): x = (V - offset - thermal*(T - T_ref)) / gain;\n"
       "# x_body = misalignment * x_axes. Written by fusegraph calibrate.\n";
  o << "format: " << kImuCalibrationFormat << "\nversion: " << kImuCalibrationVersion << "\n";
  o << "imu: " << yaml_quote(cal.imu) << "\nsource: [";
  for (size_t i = 0; i < cal.sources.size(); ++i)
    o << (i ? ", " : "") << yaml_quote(cal.sources[i]);
  o << "]\n";
  if (!cal.created.empty()) o << "created: " << yaml_quote(cal.created) << "\n";
  o << "temperature: {reference: " << yaml_number(cal.temperature_reference);
  if (cal.temperature_min) o << ", min: " << yaml_number(*cal.temperature_min);
  if (cal.temperature_max) o << ", max: " << yaml_number(*cal.temperature_max);
  o << "}\n";
  write_sensor(o, "accelerometer", cal.accelerometer);
  write_sensor(o, "gyroscope", cal.gyroscope);
  return o.str();
}

void save_imu_calibration(const ImuCalibration& cal, const std::string& path) {
  write_file_atomically(path, format_imu_calibration(cal));
}

void calibrate_channels(const ImuSensorCalibration& sensor, const double* raw, double temperature,
                        double t_ref, double* out) noexcept {
  const size_t n = sensor.channels.size();
  for (size_t j = 0; j < n; ++j) {
    out[j] = calibrate_channel(sensor.channels[j], raw[j], temperature, t_ref);  // ALGORITHM §2.2
  }
}

bool fuse_channels(const ImuSensorCalibration& sensor, const double* calibrated,
                   Eigen::Vector3d& body) noexcept {
  // ALGORITHM §2.3: with a diagonal W and rows of M that are unit vectors, (MᵀWM)⁻¹MᵀW ĉ is the
  // weighted mean of the channels of each axis.
  // Equal weights unless every channel states its noise.
  bool all_noise_known = true;
  for (const auto& c : sensor.channels) all_noise_known = all_noise_known && c.noise_std > 0.0;
  double sum[3] = {0, 0, 0};
  double weight[3] = {0, 0, 0};
  for (size_t j = 0; j < sensor.channels.size(); ++j) {
    const ImuChannelCalibration& c = sensor.channels[j];
    if (!std::isfinite(calibrated[j])) continue;
    const double sigma = c.noise_std / c.gain;
    const double w = all_noise_known ? 1.0 / (sigma * sigma) : 1.0;
    sum[c.axis] += w * calibrated[j];
    weight[c.axis] += w;
  }
  if (weight[0] <= 0.0 || weight[1] <= 0.0 || weight[2] <= 0.0) return false;
  const Eigen::Vector3d axes(sum[0] / weight[0], sum[1] / weight[1], sum[2] / weight[2]);
  body = sensor.misalignment * axes;
  return true;
}

}  // namespace fusegraph
