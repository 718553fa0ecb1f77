// Helpers shared by the simulator tests.
#pragma once

#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>

#include "fusegraph/sim/scenario.hpp"

namespace fusegraph::sim::testing {

/// A fresh folder under the system temp dir, removed on destruction.
class TempDir {
 public:
  explicit TempDir(const std::string& name)
      : path_(std::filesystem::temp_directory_path() /
              ("fusegraph_sim_" + name + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::string str() const { return path_.string(); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

/// Rotation angle (rad) between two orientations.
inline double angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return 2.0 * std::asin(std::min(1.0, (a.conjugate() * b).vec().norm()));
}

/// A scenario with every error source switched off (noise, bias, thermal terms).
inline Scenario noiseless_walk(double duration) {
  Scenario s;
  s.name = "noiseless";
  s.walking.duration = duration;
  s.walking.heel_strike = true;
  s.errors.gyro_noise_std = 0.0;
  s.errors.accel_noise_std = 0.0;
  s.errors.gyro_bias_initial.setZero();
  s.errors.gyro_bias_random_walk = 0.0;
  s.errors.gyro_bias_thermal.setZero();
  return s;
}

/// The fusegraph executable of the build tree.
inline std::string fusegraph_cli() { return std::string(FUSEGRAPH_BINARY_DIR) + "/bin/fusegraph"; }

/// A shipped file of the repository, e.g. source_file("configs/experiments/hybrid.yaml").
inline std::string source_file(const std::string& relative) {
  return std::string(FUSEGRAPH_SOURCE_DIR) + "/" + relative;
}

/// Runs `fusegraph <arguments>` with its standard output discarded; returns the exit status
/// (0 = success; a shell's status otherwise, never 0 on failure).
inline int run_fusegraph(const std::string& arguments) {
  const std::string command = fusegraph_cli() + " " + arguments + " > /dev/null";
  return std::system(command.c_str());
}

/// Simulates configs/scenarios/<name>.yaml in the SI triad layout (gx..az, what the pipelines of
/// configs/experiments read) into `out_dir`, after `edit` (e.g. a shorter duration, another
/// name). Returns the written files (<scenario name>.csv, _truth.csv, _calibration.yaml).
inline SimulationResult simulate_shipped_scenario(const std::string& name,
                                                  const std::string& out_dir,
                                                  const std::function<void(Scenario&)>& edit = {}) {
  Scenario s = load_scenario(source_file("configs/scenarios/" + name + ".yaml"));
  const double reference_temperature = s.channels.reference_temperature;
  s.channels = ChannelModel::triad();
  s.channels.reference_temperature = reference_temperature;
  if (edit) edit(s);
  return simulate_to_files(s, out_dir);
}

}  // namespace fusegraph::sim::testing
