// The simulator's files and scenario files: determinism, contents, strict YAML, shipped scenarios.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "fusegraph/io/csv.hpp"
#include "fusegraph/io/imu_calibration.hpp"
#include "fusegraph/math/rotation.hpp"
#include "sim_test_util.hpp"

namespace fusegraph::sim {
namespace {

using testing::TempDir;

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Scenario small_walk() {
  Scenario s;
  s.name = "walk";
  s.walking.duration = 10.0;
  s.walking.heel_strike = true;
  s.errors.bias_jump_rate = 0.5;
  return s;
}

TEST(SimFiles, SameSeedGivesIdenticalFilesAndAnotherSeedDifferentOnes) {
  TempDir a("det_a"), b("det_b"), c("det_c");
  Scenario s = small_walk();
  const SimulationResult ra = simulate_to_files(s, a.str());
  const SimulationResult rb = simulate_to_files(s, b.str());
  s.seed = 2;
  const SimulationResult rc = simulate_to_files(s, c.str());
  EXPECT_EQ(ra.samples, 2000);
  for (const char* f : {"walk.csv", "walk_truth.csv", "walk_calibration.yaml"}) {
    const std::string fa = slurp(a.file(f));
    EXPECT_GT(fa.size(), 100u) << f;
    EXPECT_EQ(fa, slurp(b.file(f))) << f;
  }
  EXPECT_NE(slurp(a.file("walk.csv")), slurp(c.file("walk.csv")));
  EXPECT_NE(slurp(a.file("walk_truth.csv")), slurp(c.file("walk_truth.csv")));
}

TEST(SimFiles, FilesHoldTheSamplesAndTheTrueChannelModel) {
  TempDir dir("contents");
  Scenario s = small_walk();
  s.walking.temperature_ramp = 5.0;
  simulate_to_files(s, dir.str());

  // The calibration file round-trips through the calibration helper's reader.
  const ImuCalibration cal = load_imu_calibration(dir.file("walk_calibration.yaml"));
  ASSERT_EQ(cal.accelerometer.channels.size(), 4u);
  ASSERT_EQ(cal.gyroscope.channels.size(), 4u);
  for (int j = 0; j < 4; ++j) {
    const auto& ch = cal.accelerometer.channels[static_cast<std::size_t>(j)];
    EXPECT_EQ(ch.name, s.channels.accel.names[static_cast<std::size_t>(j)]);
    EXPECT_EQ(ch.axis, s.channels.accel.axis[static_cast<std::size_t>(j)]);
    EXPECT_EQ(ch.gain, s.channels.accel.gain(j));
    EXPECT_EQ(ch.offset, s.channels.accel.offset(j));
    EXPECT_EQ(ch.thermal, s.channels.accel.thermal(j));
  }
  EXPECT_DOUBLE_EQ(*cal.temperature_max, 25.0 + 5.0 * 1999.0 / 2000.0);

  // The raw file, inverted with the file's channel model, matches the truth file within noise.
  CsvReader raw(dir.file("walk.csv"));
  CsvReader truth(dir.file("walk_truth.csv"));
  EXPECT_EQ(raw.header(), (std::vector<std::string>{"t", "g1x", "g2x", "g1y", "g2y", "a1x", "a2x",
                                                    "a1y", "a2y", "temp"}));
  const int qw = truth.column("qw"), roll = truth.column("roll"), fz = truth.column("fz");
  double sum2 = 0.0;
  int n = 0;
  while (raw.next()) {
    ASSERT_TRUE(truth.next());
    ASSERT_EQ(raw.value(0), truth.value(0));
    const Eigen::Quaterniond q(truth.value(qw), truth.value(qw + 1), truth.value(qw + 2),
                               truth.value(qw + 3));
    EXPECT_NEAR(q.norm(), 1.0, 1e-12);
    EXPECT_GE(q.w(), 0.0);
    const Eigen::Vector3d e = rotation::quaternion_to_euler(q);
    EXPECT_NEAR(e(0), truth.value(roll), 1e-12);
    const double az = calibrate_channel(cal.accelerometer.channels[3], raw.value(8), raw.value(9),
                                        cal.temperature_reference);
    sum2 += std::pow(az - truth.value(fz), 2);
    ++n;
  }
  EXPECT_FALSE(truth.next());
  EXPECT_EQ(n, 2000);
  // Noise 0.0147 m/s², ×2 in dynamic phases (60 % of the time): rms between σ and 2σ.
  const double rms = std::sqrt(sum2 / n);
  EXPECT_GT(rms, 0.0147);
  EXPECT_LT(rms, 2 * 0.0147);
}

TEST(SimFiles, SampledTrueRatesIntegrateToTheTrueOrientation) {
  // Reads the truth file only: integrating its body-rate columns on the 200 Hz samples (trapezoidal
  // rate plus the commutation term, 2nd order) reproduces its quaternion columns. Applying the
  // same increments in the world frame instead (the wrong convention) does not.
  TempDir dir("integrate");
  Scenario s = small_walk();
  s.walking.duration = 60.0;
  simulate_to_files(s, dir.str());
  CsvReader truth(dir.file("walk_truth.csv"));
  const int qw = truth.column("qw"), wx = truth.column("wx");
  auto quat = [&] {
    return Eigen::Quaterniond(truth.value(qw), truth.value(qw + 1), truth.value(qw + 2),
                              truth.value(qw + 3));
  };
  auto rate = [&] {
    return Eigen::Vector3d(truth.value(wx), truth.value(wx + 1), truth.value(wx + 2));
  };
  ASSERT_TRUE(truth.next());
  Eigen::Quaterniond q = quat(), q_world = quat();
  Eigen::Vector3d w0 = rate();
  double t0 = truth.value(0), worst = 0.0, worst_world = 0.0;
  while (truth.next()) {
    const double dt = truth.value(0) - t0;
    const Eigen::Vector3d w1 = rate();
    // Mean rate plus the commutation term (ω₀ × ω₁)·dt²/12: 4th order in dt.
    const Eigen::Vector3d phi = 0.5 * (w0 + w1) * dt + w0.cross(w1) * dt * dt / 12.0;
    q = rotation::propagate_attitude<double>(q, phi / dt, dt);
    q_world = (rotation::quaternion_exp<double>(phi) * q_world).normalized();
    worst = std::max(worst, testing::angle_between(q, quat()));
    worst_world = std::max(worst_world, testing::angle_between(q_world, quat()));
    w0 = w1;
    t0 = truth.value(0);
  }
  EXPECT_LT(worst, 2e-4);  // rad over 60 s (12 000 steps); measured 5.1e-5
  EXPECT_GT(worst_world, 100 * worst);
}

TEST(SimFiles, ScenarioTypoIsAnErrorWithFileLineAndKey) {
  TempDir dir("typo");
  const std::string path = dir.file("bad.yaml");
  std::ofstream(path) << "scenario: walking\nname: x\nmotion:\n  gait_period: 1.0\n"
                         "  quasi_static_fractoin: 0.3\n";
  try {
    load_scenario(path);
    FAIL() << "a typo must be an error";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.yaml:5"), std::string::npos) << what;
    EXPECT_NE(what.find("quasi_static_fractoin"), std::string::npos) << what;
  }
  std::ofstream(path) << "scenario: walking\nsession: {hold: 3}\n";  // session is not for walking
  EXPECT_THROW(load_scenario(path), ConfigError);
  std::ofstream(path) << "scenario: walking\nmotion: {quasi_static_fraction: 1.5}\n";
  EXPECT_THROW(load_scenario(path), ConfigError);
  std::ofstream(path) << "scenario: walking\ngyro: {markov_std: 0.01, markov_tau: 0}\n";
  EXPECT_THROW(load_scenario(path), ConfigError);  // τ must be > 0
  std::ofstream(path) << "scenario: walking\ngyro: {markov_std: 0.01, markov_tau: 50}\n";
  EXPECT_EQ(load_scenario(path).errors.gyro_markov_tau, 50.0);
  std::ofstream(path) << "scenario: walking\nchannels: {gyroscope: {gain: [1, 2]}}\n";
  EXPECT_THROW(load_scenario(path), ConfigError);
  // A heel strike longer than the dynamic phase (0.4 · 1.0 s) would never be generated.
  std::ofstream(path) << "scenario: walking\nmotion:\n  gait_period: 1.0\n"
                         "  quasi_static_fraction: 0.6\n"
                         "  heel_strike: {enabled: true, duration: 0.4}\n";
  try {
    load_scenario(path);
    FAIL() << "a heel strike that cannot fit must be an error";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.yaml:5"), std::string::npos) << what;
    EXPECT_NE(what.find("duration"), std::string::npos) << what;
    EXPECT_NE(what.find("0.4"), std::string::npos) << what;
  }
  std::ofstream(path) << "scenario: walking\nmotion:\n  gait_period: 1.0\n"
                         "  quasi_static_fraction: 0.6\n"
                         "  heel_strike: {enabled: true, duration: 0.39}\n";
  EXPECT_EQ(load_scenario(path).walking.heel_strike_duration, 0.39);
}

TEST(SimFiles, ShippedScenariosLoadAndSaySomethingDifferent) {
  const std::string dir = std::string(FUSEGRAPH_SOURCE_DIR) + "/configs/scenarios/";
  const Scenario standing = load_scenario(dir + "standing.yaml");
  const Scenario slow = load_scenario(dir + "slow_walk.yaml");
  const Scenario fast = load_scenario(dir + "fast_walk_impacts.yaml");
  const Scenario jumps = load_scenario(dir + "bias_jumps.yaml");
  const Scenario thermal = load_scenario(dir + "thermal_ramp.yaml");
  const Scenario session = load_scenario(dir + "calibration_session.yaml");
  EXPECT_EQ(standing.walking.quasi_static_fraction, 1.0);
  EXPECT_LT(fast.walking.gait_period, slow.walking.gait_period);
  EXPECT_TRUE(fast.walking.heel_strike);
  EXPECT_GT(jumps.errors.bias_jump_rate, 0.0);
  EXPECT_NE(thermal.walking.temperature_ramp, 0.0);
  EXPECT_EQ(session.kind, "calibration_session");
  EXPECT_GE(session.session.temperatures.size(), 3u);
}

}  // namespace
}  // namespace fusegraph::sim
