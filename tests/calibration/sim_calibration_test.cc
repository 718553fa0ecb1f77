// Cross-check of two independent parts: the simulator's calibration session (framework/simulate,
// ALGORITHM §3.1) calibrated by the Ceres calibration library (calibration/, §3.3–3.4) must give
// back the simulator's true k, α, β within the tolerances of issue 4.
#include <gtest/gtest.h>

#include <cstdio>

#include "fusegraph/calibration/calibration.hpp"
#include "sim_test_util.hpp"

namespace fusegraph::sim {
namespace {

TEST(SimCalibration, CeresCalibrationRecoversTheSimulatedChannelModel) {
  testing::TempDir dir("calibration");
  const Scenario s = load_scenario(std::string(FUSEGRAPH_SOURCE_DIR) +
                                   "/configs/scenarios/calibration_session.yaml");
  const SimulationResult files = simulate_to_files(s, dir.str());
  const ChannelModel& truth = s.channels;

  calib::LogColumns columns;
  columns.accel = truth.accel.names;
  columns.gyro = truth.gyro.names;
  columns.temperature = "temp";
  columns.time = "t";
  const calib::ImuLog log = calib::load_imu_log(files.raw_path, columns);
  calib::CalibrationOptions o;
  o.accel_axes = truth.accel.axis;
  o.gyro_axes = truth.gyro.axis;
  o.accel_nominal = {0.1, 0.1, 0.1, 0.1};     // datasheet: ≈ 1 V/g
  o.gyro_nominal = {0.57, 0.57, 0.57, 0.57};  // datasheet: ≈ 10 mV/(°/s)
  o.temperature_reference = truth.reference_temperature;
  const calib::CalibrationReport r = calib::calibrate_imu(log, o);

  // Issue 4: k within 1e-4 relative, α within 1e-3 of full scale (±2 g → 4 g·k for the
  // accelerometer, ±5 rad/s → 10 rad/s·k for the gyro), β within 2 %.
  const ImuSensorCalibration* sensors[] = {&r.calibration.accelerometer, &r.calibration.gyroscope};
  const ChannelSet* sets[] = {&truth.accel, &truth.gyro};
  const double full_range[] = {4.0 * 9.80665, 10.0};
  double worst_gain[2] = {0, 0}, worst_offset[2] = {0, 0}, worst_thermal[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    ASSERT_EQ(static_cast<int>(sensors[k]->channels.size()), sets[k]->size());
    for (int j = 0; j < sets[k]->size(); ++j) {
      const ImuChannelCalibration& c = sensors[k]->channels[static_cast<std::size_t>(j)];
      SCOPED_TRACE(c.name);
      EXPECT_NEAR(c.gain / sets[k]->gain(j), 1.0, 1e-4);
      EXPECT_NEAR(c.offset, sets[k]->offset(j), 1e-3 * full_range[k] * sets[k]->gain(j));
      EXPECT_TRUE(c.thermal_identified);
      EXPECT_NEAR(c.thermal / sets[k]->thermal(j), 1.0, 0.02);
      worst_gain[k] = std::max(worst_gain[k], std::abs(c.gain / sets[k]->gain(j) - 1.0));
      worst_offset[k] = std::max(worst_offset[k], std::abs(c.offset - sets[k]->offset(j)));
      worst_thermal[k] =
          std::max(worst_thermal[k], std::abs(c.thermal / sets[k]->thermal(j) - 1.0));
    }
  }
  for (int k = 0; k < 2; ++k) {
    std::printf(
        "%s: worst |k/k_true - 1| %.2e, |alpha - alpha_true| %.2e V, |beta/beta_true - 1| "
        "%.2e\n",
        k == 0 ? "accelerometer" : "gyroscope", worst_gain[k], worst_offset[k], worst_thermal[k]);
  }
  for (double e : r.norm_errors) EXPECT_LT(std::abs(e), 0.01);  // m/s², every static pose

  // noise_std: the simulator's white noise per sample (SI) times the channel gain, within 5 %
  // (the estimate pools ~10⁵ samples; the session's temperature soaks and the gyro bias random
  // walk must not leak into it).
  const double sigma_si[] = {s.errors.accel_noise_std, s.errors.gyro_noise_std};
  for (int k = 0; k < 2; ++k) {
    for (int j = 0; j < sets[k]->size(); ++j) {
      const ImuChannelCalibration& c = sensors[k]->channels[static_cast<std::size_t>(j)];
      const double expected = sigma_si[k] * sets[k]->gain(j);
      EXPECT_NEAR(c.noise_std / expected, 1.0, 0.05) << c.name;
      std::printf("%s noise_std %.3g V, true %.3g V\n", c.name.c_str(), c.noise_std, expected);
    }
  }
}

}  // namespace
}  // namespace fusegraph::sim
