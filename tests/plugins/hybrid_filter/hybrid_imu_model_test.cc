// imu_model through a Graph built from YAML (plugins linked statically): SI values recovered
// from raw seed-layout channels with a calibration file, a faulty channel flagged, and the
// channel names checked against the calibration's.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "fusegraph/graph.hpp"
#include "fusegraph/io/imu_calibration.hpp"
#include "fusegraph_test_support.hpp"
#include "hybrid_plugins_fixture.hpp"

namespace fusegraph {
namespace {

using test_support::static_graph_options;

// Seed layout (ALGORITHM §2.1): accel channels on axes [0, 0, 1, 2], gyro [0, 0, 1, 2].
ImuCalibration seed_layout_calibration() {
  ImuCalibration cal;
  cal.imu = "seed";
  cal.temperature_reference = 25.0;
  const int axes[4] = {0, 0, 1, 2};
  for (auto [sensor, unit] :
       {std::pair{&cal.accelerometer, "m/s^2"}, std::pair{&cal.gyroscope, "rad/s"}}) {
    sensor->unit = unit;
    for (int j = 0; j < 4; ++j) {
      ImuChannelCalibration c;
      c.name = std::string(unit[0] == 'm' ? "a" : "w") + std::to_string(j);
      c.axis = axes[j];
      c.gain = 0.1 + 0.02 * j;
      c.offset = 1.5 - 0.3 * j;
      c.thermal = unit[0] == 'm' ? 1e-3 * (j + 1) : 0.0;
      c.noise_std = 1e-3 * c.gain;  // 1e-3 in physical units
      sensor->channels.push_back(c);
    }
  }
  return cal;
}

// The SI values behind a raw log.
struct ImuTruth {
  std::vector<Eigen::Vector3d> accel, gyro;
};

// 200 rows of raw channels t, a0..a3, w0..w3, temp through `cal`'s gains, offsets and thermal
// terms; accelerometer channel 1 reads 0.01 high from row 150 on (a fault).
ImuTruth write_raw_log(const ImuCalibration& cal, const std::string& path) {
  std::ofstream f(path);
  f.precision(17);
  f << "t,a0,a1,a2,a3,w0,w1,w2,w3,temp\n";
  ImuTruth truth;
  for (int k = 0; k < 200; ++k) {
    const double temp = 15.0 + 0.1 * k;
    const Eigen::Vector3d a(std::sin(0.1 * k), 9.0 * std::cos(0.05 * k), 2.0 - 0.01 * k);
    const Eigen::Vector3d w(0.3 * std::cos(0.2 * k), -0.1, 0.02 * k);
    truth.accel.push_back(a);
    truth.gyro.push_back(w);
    f << k * 0.005;
    for (const auto& [sensor, x] :
         {std::pair{&cal.accelerometer, a}, std::pair{&cal.gyroscope, w}}) {
      for (int j = 0; j < 4; ++j) {
        const auto& c = sensor->channels[j];
        double v = c.gain * x(c.axis) + c.offset + c.thermal * (temp - 25.0);
        if (sensor == &cal.accelerometer && j == 1 && k >= 150) v += 0.01;  // channel fault
        f << ',' << v;
      }
    }
    f << ',' << temp << '\n';
  }
  return truth;
}

// csv_source of the raw log → imu_model with the calibration file → csv_sink of its outputs.
std::string imu_model_yaml(const std::string& log, const std::string& cal_path,
                           const std::string& out) {
  return "nodes:\n  src:\n    type: csv_source\n    params:\n      path: " + log +
         R"(
      outputs:
        raw:  {type: vector<8>, columns: [a0, a1, a2, a3, w0, w1, w2, w3]}
        temp: {type: scalar, columns: [temp]}
  model: {type: imu_model, params: {calibration: )" +
         cal_path + R"(, axis_map: [[0, 1, 0], [1, 0, 0], [0, 0, -1]]}}
  out: {type: csv_sink, params: {path: )" +
         out + R"(, inputs: [accel, gyro, accel_disagreement, gyro_disagreement]}}
connections:
)" +
         test_support::connection_lines({"src.raw -> model.raw", "src.temp -> model.temperature",
                                         "model.accel -> out.accel", "model.gyro -> out.gyro",
                                         "model.accel_disagreement -> out.accel_disagreement",
                                         "model.gyro_disagreement -> out.gyro_disagreement"});
}

// The sink's rows against the truth turned by the axis map, the fault's share included.
void expect_si_values(const std::vector<std::vector<double>>& rows, const ImuTruth& truth,
                      const ImuCalibration& cal) {
  Eigen::Matrix3d map;
  map << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d a = map * truth.accel[k], w = map * truth.gyro[k];
    // With the fault, axis 0 is the (equal-weight) mean of a good and a +0.1 m/s² channel.
    const double fault = k >= 150 ? 0.5 * 0.01 / cal.accelerometer.channels[1].gain : 0.0;
    const Eigen::Vector3d a_expected = a + map * Eigen::Vector3d(fault, 0, 0);
    for (int i = 0; i < 3; ++i) {
      ASSERT_NEAR(rows[k][1 + i], a_expected(i), 1e-9) << "k=" << k;
      ASSERT_NEAR(rows[k][4 + i], w(i), 1e-9);
    }
    ASSERT_EQ(rows[k][7], k >= 150 ? 1.0 : 0.0) << "4σ disagreement flag, k=" << k;
    ASSERT_EQ(rows[k][8], 0.0);
  }
}

TEST_F(HybridPlugins, ImuModelRecoversSiValuesFromSeedLayoutChannels) {
  const ImuCalibration cal = seed_layout_calibration();
  const std::string cal_path = path("imu.yaml");
  save_imu_calibration(cal, cal_path);
  const std::string log = path("raw.csv"), out = path("si.csv");
  const ImuTruth truth = write_raw_log(cal, log);
  const std::string text = imu_model_yaml(log, cal_path, out);
  Graph g = Graph::from_yaml(text, "imu.yaml", tmp_.root().string(), static_graph_options());
  g.run();
  std::vector<std::string> header;
  const auto rows = read(out, &header);
  ASSERT_EQ(rows.size(), 200u);
  ASSERT_NO_FATAL_FAILURE(expect_si_values(rows, truth, cal));

  // Issue 14 item 6: the columns given must be the calibration's channels, in its order.
  const auto run_with = [&](const std::string& columns, const std::string& extra) -> std::string {
    std::string edited = text;
    edited.replace(edited.find("[a0, a1, a2, a3, w0, w1, w2, w3]"), 32, columns);
    edited.replace(edited.find("axis_map:"), 9, extra + "axis_map:");
    try {
      Graph h = Graph::from_yaml(edited, "imu.yaml", tmp_.root().string(), static_graph_options());
      h.run();
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  };
  const std::string swapped = run_with("[a1, a0, a2, a3, w0, w1, w2, w3]", "");
  EXPECT_NE(swapped.find("nodes.model.params.calibration"), std::string::npos) << swapped;
  EXPECT_NE(swapped.find("are [a0, a1, a2, a3, w0, w1, w2, w3]"), std::string::npos) << swapped;
  EXPECT_NE(swapped.find("the same names in another order"), std::string::npos) << swapped;
  const std::string other = run_with("[a0, a1, a2, a3, w0, w1, w2, temp]", "");
  EXPECT_NE(other.find("check_channel_names: false"), std::string::npos) << other;
  EXPECT_EQ(run_with("[a1, a0, a2, a3, w0, w1, w2, w3]", "check_channel_names: false, "), "");
}

}  // namespace
}  // namespace fusegraph
