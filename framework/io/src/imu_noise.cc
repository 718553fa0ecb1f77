// IMU noise file (ALGORITHM §3.5) and the atomic file writer shared with the calibration file.
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "fusegraph/io/imu_calibration.hpp"
#include "fusegraph/params.hpp"
#include "imu_file_format.hpp"

namespace fusegraph {
namespace {

using detail::yaml_number;
using detail::yaml_quote;

double required_nonnegative(const Params& m, std::string_view key, std::string_view unit) {
  return m.required_number(key, "Allan deviation fit", Check::nonnegative(), unit);
}

}  // namespace

ImuNoise parse_imu_noise(const ConfigPtr& root_node) {
  const Params root(root_node, "", "");
  detail::check_format(root, kImuNoiseFormat, kImuNoiseVersion);
  ImuNoise n;
  n.imu = root.text("imu", "", "IMU name");
  n.sources = root.texts("source", {}, "input files the fit came from");
  n.created = root.text("created", "", "ISO-8601 UTC time of writing");
  n.sample_rate = root.required_number("sample_rate", "sample rate", Check::positive(), "Hz");
  if (root.has("accelerometer")) {
    const Params a = root.child("accelerometer", "accelerometer noise");
    ImuNoise::Accelerometer acc;
    acc.white_noise_density = required_nonnegative(a, "white_noise_density", "m/s²/√Hz");
    acc.sigma_per_sample = required_nonnegative(a, "sigma_per_sample", "m/s²");
    acc.bias_instability = required_nonnegative(a, "bias_instability", "m/s²");
    acc.random_walk = required_nonnegative(a, "random_walk", "m/s²/√s");
    n.accelerometer = acc;
  }
  if (root.has("gyroscope")) {
    const Params g = root.child("gyroscope", "gyroscope noise");
    ImuNoise::Gyroscope gyr;
    gyr.white_noise_density = required_nonnegative(g, "white_noise_density", "rad/s/√Hz");
    gyr.sigma_per_sample = required_nonnegative(g, "sigma_per_sample", "rad/s");
    gyr.bias_instability = required_nonnegative(g, "bias_instability", "rad/s");
    gyr.rate_random_walk = required_nonnegative(g, "rate_random_walk", "rad/s/√s");
    gyr.drift_q = required_nonnegative(g, "drift_q", "(rad/s)²/s");
    n.gyroscope = gyr;
  }
  if (!n.accelerometer && !n.gyroscope) {
    throw ConfigError(root.where(), "accelerometer",
                      "missing required key: at least one of accelerometer, gyroscope");
  }
  root.check_all_used();
  return n;
}

ImuNoise load_imu_noise(const std::string& path) { return parse_imu_noise(load_yaml_file(path)); }

std::string format_imu_noise(const ImuNoise& n) {
  std::ostringstream o;
  o << "# IMU noise from the Allan deviation (ALGORITHM §3.5). Written by fusegraph calibrate.\n";
  o << "format: " << kImuNoiseFormat << "\nversion: " << kImuNoiseVersion << "\n";
  if (!n.imu.empty()) o << "imu: " << yaml_quote(n.imu) << "\n";
  o << "source: [";
  for (size_t i = 0; i < n.sources.size(); ++i) o << (i ? ", " : "") << yaml_quote(n.sources[i]);
  o << "]\n";
  if (!n.created.empty()) o << "created: " << yaml_quote(n.created) << "\n";
  if (n.accelerometer) {
    const auto& a = *n.accelerometer;
    o << "accelerometer:\n  white_noise_density: " << yaml_number(a.white_noise_density)
      << "  # m/s^2/sqrt(Hz)\n  sigma_per_sample: " << yaml_number(a.sigma_per_sample)
      << "  # m/s^2\n  bias_instability: " << yaml_number(a.bias_instability)
      << "  # m/s^2\n  random_walk: " << yaml_number(a.random_walk) << "  # m/s^2/sqrt(s)\n";
  }
  if (n.gyroscope) {
    const auto& g = *n.gyroscope;
    o << "gyroscope:\n  white_noise_density: " << yaml_number(g.white_noise_density)
      << "  # rad/s/sqrt(Hz)\n  sigma_per_sample: " << yaml_number(g.sigma_per_sample)
      << "  # rad/s\n  bias_instability: " << yaml_number(g.bias_instability)
      << "  # rad/s\n  rate_random_walk: " << yaml_number(g.rate_random_walk)
      << "  # rad/s/sqrt(s)\n  drift_q: " << yaml_number(g.drift_q) << "  # (rad/s)^2/s\n";
  }
  o << "sample_rate: " << yaml_number(n.sample_rate) << "  # Hz\n";
  return o.str();
}

void save_imu_noise(const ImuNoise& noise, const std::string& path) {
  write_file_atomically(path, format_imu_noise(noise));
}

void write_file_atomically(const std::string& path, const std::string& text) {
  static std::atomic<unsigned> counter{0};
  const std::filesystem::path target(path);
  const std::string tmp =
      (target.parent_path() / ("." + target.filename().string() + ".tmp." +
                               std::to_string(::getpid()) + "." + std::to_string(counter++)))
          .string();
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw std::runtime_error(path + ": cannot write: " + std::strerror(errno));
  const bool written = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  const bool flushed = std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
  const bool closed = std::fclose(f) == 0;
  if (!written || !flushed || !closed) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": write failed: " + why);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot rename temporary file: " + why);
  }
}

}  // namespace fusegraph
