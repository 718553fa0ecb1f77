// Helpers shared by the simulator tests.
#pragma once

#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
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

}  // namespace fusegraph::sim::testing
