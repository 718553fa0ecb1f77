// Synthetic recovery with known truth (issue 4): k within 1e-4 relative, α within 1e-3 of full
// scale (1 g, or 1 rad/s for the gyro, in raw units), β within 2 %; and the bad-input errors.
#include "calib_synthetic.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

using fusegraph::calib::CalibrationError;
using fusegraph::calib::CalibrationReport;

namespace {

void expect_recovered(const std::vector<synthetic::Channel>& truth,
                      const fusegraph::ImuSensorCalibration& got, double full_scale,
                      double gain_tol, const char* what) {
  ASSERT_EQ(got.channels.size(), truth.size());
  for (std::size_t j = 0; j < truth.size(); ++j) {
    const auto& t = truth[j];
    const auto& c = got.channels[j];
    const double gain_err = std::fabs(c.gain / t.gain - 1.0);
    const double off_err = std::fabs(c.offset - t.offset) / (t.gain * full_scale);
    const double th_err = std::fabs(c.thermal / t.thermal - 1.0);
    EXPECT_LT(gain_err, gain_tol) << what << " channel " << j << " gain " << c.gain;
    EXPECT_LT(off_err, 1e-3) << what << " channel " << j << " offset " << c.offset;
    EXPECT_LT(th_err, 0.02) << what << " channel " << j << " thermal " << c.thermal;
    EXPECT_TRUE(c.thermal_identified);
    // The reported 1σ must be honest: the true error within 5σ.
    EXPECT_LT(std::fabs(c.gain - t.gain), 5 * c.gain_std + 1e-12) << what << " " << j;
    EXPECT_GT(c.gain_std, 0.0);
    std::printf(
        "%s ch%zu: gain rel err %.2e (std %.2e), offset err %.2e FS, thermal rel err %.2e\n", what,
        j, gain_err, c.gain_std / t.gain, off_err, th_err);
  }
  EXPECT_TRUE(got.misalignment.isApprox(Eigen::Matrix3d::Identity(), 1e-9));
}

void run_recovery(const synthetic::Truth& truth, const char* name) {
  const auto log = synthetic::generate(truth);
  const auto o = synthetic::options_for(truth);
  const CalibrationReport r = fusegraph::calib::calibrate_imu(log, o);
  std::printf(
      "%s: m = %g, %zu intervals, %zu distinct poses, accel rms %.2e m/s^2, "
      "gyro dir rms %.2e rad over %d transitions\n",
      name, r.multiplier, r.intervals, r.distinct_poses, r.calibration.accelerometer.residual_rms,
      r.gyro_fit.residual_rms, r.gyro_fit.transitions_used);
  EXPECT_EQ(r.intervals, 1 + truth.temperatures.size() * truth.poses_per_temperature);
  expect_recovered(truth.accel, r.calibration.accelerometer, truth.gravity, 1e-4, "accel");
  expect_recovered(truth.gyro, r.calibration.gyroscope, 1.0, 1e-3, "gyro");
  for (double e : r.norm_errors) EXPECT_LT(std::fabs(e), 0.01);
  EXPECT_NEAR(*r.calibration.temperature_min, 10.0, 1e-12);
  EXPECT_NEAR(*r.calibration.temperature_max, 40.0, 1e-12);
}

}  // namespace

TEST(CalibSynthetic, Seed4LayoutRecoversTruth) { run_recovery(synthetic::seed4_truth(), "seed4"); }

TEST(CalibSynthetic, TriadRecoversTruth) { run_recovery(synthetic::triad_truth(), "triad"); }

TEST(CalibSynthetic, OneTemperatureFixesThermalToZeroAndSaysSo) {
  synthetic::Truth truth = synthetic::triad_truth();
  truth.temperatures = {25.0, 25.0};
  for (auto& c : truth.accel) c.thermal = 0.0;
  const auto r =
      fusegraph::calib::calibrate_imu(synthetic::generate(truth), synthetic::options_for(truth));
  for (const auto& c : r.calibration.accelerometer.channels) {
    EXPECT_FALSE(c.thermal_identified);
    EXPECT_EQ(c.thermal, 0.0);
    EXPECT_EQ(c.thermal_std, 0.0);
  }
  for (std::size_t j = 0; j < truth.accel.size(); ++j) {
    EXPECT_LT(std::fabs(r.calibration.accelerometer.channels[j].gain / truth.accel[j].gain - 1),
              1e-4);
  }
  for (const auto& c : r.calibration.gyroscope.channels) EXPECT_FALSE(c.thermal_identified);
}

TEST(CalibSynthetic, FlippedGyroGoesIntoTheMisalignment) {
  synthetic::Truth truth = synthetic::triad_truth();
  for (auto& c : truth.gyro) c.gain = -c.gain;  // the gyro axes point the other way
  auto o = synthetic::options_for(truth);
  for (auto& k : o.gyro_nominal) k = std::fabs(k);  // and the datasheet does not say so
  const auto r = fusegraph::calib::calibrate_imu(synthetic::generate(truth), o);
  EXPECT_TRUE(r.calibration.gyroscope.misalignment.isApprox(-Eigen::Matrix3d::Identity(), 1e-9));
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_LT(std::fabs(r.calibration.gyroscope.channels[j].gain / -truth.gyro[j].gain - 1), 1e-3);
  }
}

TEST(CalibBadInput, TooFewPosesSaysHowManyAreNeeded) {
  synthetic::Truth truth = synthetic::triad_truth();
  truth.temperatures = {25.0};
  truth.poses_per_temperature = 4;  // with the initial period: 5 intervals, 6 parameters
  try {
    fusegraph::calib::calibrate_imu(synthetic::generate(truth), synthetic::options_for(truth));
    FAIL() << "calibrated from 5 intervals";
  } catch (const CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("found 5 usable static intervals"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("needs at least 6"), std::string::npos) << e.what();
  }
}

TEST(CalibBadInput, NoStaticInterval) {
  synthetic::Truth truth = synthetic::triad_truth();
  truth.temperatures = {25.0};
  truth.init_s = 0.0;
  truth.hold_s = 0.0;  // it never stops moving
  auto o = synthetic::options_for(truth);
  o.detector.init_duration = 2.0;
  try {
    fusegraph::calib::calibrate_imu(synthetic::generate(truth), o);
    FAIL();
  } catch (const CalibrationError& e) {
    std::printf("no static interval: %s\n", e.what());
    EXPECT_NE(std::string(e.what()).find("static interval"), std::string::npos) << e.what();
  }
}

// Issue 16 item 5: a sample-counter time column read as seconds said "the log (15969 samples)
// is shorter than the initial static period". The log is not short: its time unit is wrong.
TEST(CalibBadInput, ATimeColumnInSamplesAsksForTheTimeScale) {
  const synthetic::Truth truth = synthetic::triad_truth();
  fusegraph::calib::ImuLog log = synthetic::generate(truth);
  for (std::size_t i = 0; i < log.size(); ++i) log.time[i] = static_cast<double>(i);
  log.sample_rate = 1.0;  // what the loader measures from such a column
  auto o = synthetic::options_for(truth);
  o.detector.init_duration = 2.0;
  try {
    fusegraph::calib::calibrate_imu(log, o);
    FAIL();
  } catch (const CalibrationError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("sample rate of 1 Hz"), std::string::npos) << what;
    EXPECT_NE(what.find("columns.time_scale"), std::string::npos) << what;
    EXPECT_EQ(what.find("shorter"), std::string::npos) << what;
  }
}

TEST(CalibBadInput, SaturatedIntervalsAreDroppedAndReported) {
  synthetic::Truth truth = synthetic::triad_truth();
  truth.temperatures = {25.0};
  // Raw values clip at 2000 counts: the +z face (214.8·9.8 − 29 ≈ 2077) saturates.
  truth.saturation = 2000.0;
  auto o = synthetic::options_for(truth);
  o.accel_saturation = {-2000.0, 2000.0};
  o.gyro_saturation = {-2000.0, 2000.0};
  const auto r = fusegraph::calib::calibrate_imu(synthetic::generate(truth), o);
  std::printf("saturation: %zu intervals dropped, %zu kept\n", r.saturated_intervals, r.intervals);
  EXPECT_GT(r.saturated_intervals, 0u);  // the saturated poses were not used ...
  for (double e : r.norm_errors) EXPECT_LT(std::fabs(e), 0.01);
  for (std::size_t j = 0; j < 3; ++j) {  // ... and the 7 left still give the truth (less precisely)
    EXPECT_LT(std::fabs(r.calibration.accelerometer.channels[j].gain / truth.accel[j].gain - 1),
              1e-3);
  }
  // Without the limits the clipped values are used: the fit is visibly wrong.
  o.accel_saturation = {};
  o.gyro_saturation = {};
  const auto bad = fusegraph::calib::calibrate_imu(synthetic::generate(truth), o);
  EXPECT_GT(bad.calibration.accelerometer.residual_rms, 0.01);
}

TEST(CalibSynthetic, AccelerometerMisalignmentIsRecovered) {
  synthetic::Truth truth = synthetic::triad_truth();
  truth.accel_misalignment << 1, 0.012, -0.008, 0, 1, 0.005, 0, 0, 1;  // imu_tk's triangular T
  auto o = synthetic::options_for(truth);
  o.accel_misalignment = fusegraph::calib::Choice::kOn;
  const auto r = fusegraph::calib::calibrate_imu(synthetic::generate(truth), o);
  const Eigen::Matrix3d& t = r.calibration.accelerometer.misalignment;
  std::printf("misalignment error %.2e\n", (t - truth.accel_misalignment).cwiseAbs().maxCoeff());
  EXPECT_LT((t - truth.accel_misalignment).cwiseAbs().maxCoeff(), 1e-4);
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_LT(std::fabs(r.calibration.accelerometer.channels[j].gain / truth.accel[j].gain - 1),
              1e-4);
  }
  // Without the misalignment term the same data leave a visible residual.
  o.accel_misalignment = fusegraph::calib::Choice::kOff;
  const auto plain = fusegraph::calib::calibrate_imu(synthetic::generate(truth), o);
  EXPECT_GT(plain.calibration.accelerometer.residual_rms,
            5 * r.calibration.accelerometer.residual_rms);
}

TEST(CalibSynthetic, GyroMisalignmentIsRecovered) {
  synthetic::Truth truth = synthetic::triad_truth();
  truth.gyro_misalignment << 1, 0.01, -0.006, -0.004, 1, 0.008, 0.007, -0.003, 1;
  auto o = synthetic::options_for(truth);
  o.gyro_misalignment = fusegraph::calib::Choice::kOn;
  const auto r = fusegraph::calib::calibrate_imu(synthetic::generate(truth), o);
  const Eigen::Matrix3d& t = r.calibration.gyroscope.misalignment;
  const double err = (t - truth.gyro_misalignment).cwiseAbs().maxCoeff();
  std::printf("gyro misalignment error %.2e\n", err);
  EXPECT_LT(err, 1e-3);
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_LT(std::fabs(r.calibration.gyroscope.channels[j].gain / truth.gyro[j].gain - 1), 1e-3);
  }
}

// Issue 13 item 4: thirteen static intervals in one orientation (separated by shakes, so the
// detector sees them as intervals) gave status ok, an accelerometer gain 1000× off "± 4.5e-05"
// and gyro gains of 592 to 36 703. The poses must span the directions the model needs.
TEST(CalibSynthetic, PosesInOneOrientationAreRefusedNamingTheSpread) {
  const synthetic::Truth truth = synthetic::triad_truth();
  fusegraph::calib::ImuLog log;
  log.sample_rate = truth.rate;
  log.accel.resize(3);
  log.gyro.resize(3);
  log.accel_names = {"a0", "a1", "a2"};
  log.gyro_names = {"w0", "w1", "w2"};
  std::mt19937 rng(5);
  std::normal_distribution<double> na(0.0, truth.accel_noise), ng(0.0, truth.gyro_noise);
  const auto emit = [&](const Eigen::Vector3d& f, const Eigen::Vector3d& w) {
    for (std::size_t j = 0; j < 3; ++j) {
      const auto& a = truth.accel[j];
      log.accel[j].push_back(a.gain * (f[a.axis] + na(rng)) + a.offset);
      const auto& g = truth.gyro[j];
      log.gyro[j].push_back(g.gain * (w[g.axis] + ng(rng)) + g.offset);
    }
    log.time.push_back(static_cast<double>(log.time.size()) / truth.rate);
  };
  const Eigen::Vector3d up(0.0, 0.0, truth.gravity);
  for (int i = 0; i < 6000; ++i) emit(up, Eigen::Vector3d::Zero());  // 30 s at rest
  for (int pose = 0; pose < 13; ++pose) {
    for (int i = 0; i < 200; ++i) {  // a 1 s shake, back to the same orientation
      const double s = std::sin(2.0 * std::numbers::pi * 3.0 * i / 200.0);
      emit(up + Eigen::Vector3d(3.0 * s, -2.0 * s, 0.0), Eigen::Vector3d(0.5 * s, 0.3 * s, 0.0));
    }
    for (int i = 0; i < 600; ++i) emit(up, Eigen::Vector3d::Zero());  // 3 s still
  }
  for (const bool nominal : {true, false}) {
    fusegraph::calib::CalibrationOptions o = synthetic::options_for(truth);
    if (!nominal) {
      o.accel_nominal.clear();
      o.gyro_nominal.clear();
    }
    try {
      fusegraph::calib::calibrate_imu(log, o);
      ADD_FAILURE() << "calibrated a log whose poses are all in one orientation";
    } catch (const CalibrationError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("do not span the directions"), std::string::npos) << what;
      EXPECT_NE(what.find("across 14 poses"), std::string::npos) << what;  // rest + 13
    }
  }
}

/// Adds a rotation about the vertical to the gyro channels of `log`, samples [begin, begin +
/// rates.size()) inside the hold that starts at `hold` (600 samples at 10 °C): the body's
/// vertical there is gravity's direction, from the true channel model; `rates` in rad/s.
void turn_about_the_vertical(const synthetic::Truth& truth, fusegraph::calib::ImuLog& log,
                             std::size_t hold, std::size_t begin,
                             const std::vector<double>& rates) {
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  for (std::size_t j = 0; j < 3; ++j) {
    const auto& c = truth.accel[j];
    double mean = 0.0;
    for (std::size_t i = hold; i < hold + 600; ++i) mean += log.accel[j][i] / 600.0;
    up[c.axis] = (mean - c.offset - c.thermal * (10.0 - 25.0)) / c.gain;
  }
  up.normalize();
  for (std::size_t i = 0; i < rates.size(); ++i) {
    for (std::size_t j = 0; j < 3; ++j) {
      log.gyro[j][begin + i] += truth.gyro[j].gain * up[truth.gyro[j].axis] * rates[i];
    }
  }
}

// Issue 16 item 1: a 20° turn about the vertical (peak 45 °/s) inside a rest leaves the
// accelerometer steady, so an accelerometer-only detector takes it as rest, and the gyro offsets
// come out ~3 counts high (the turn's mean rate over the interval, spread over 37 intervals).
// With the gyro quiet too, the turn splits its interval, is listed with the reason, and the
// gyro is recovered as in a clean session.
TEST(CalibSynthetic, ATurnAboutTheVerticalInsideARestIsNotTakenAsRest) {
  const synthetic::Truth truth = synthetic::triad_truth();
  fusegraph::calib::ImuLog log = synthetic::generate(truth);
  // The first hold after the initial rest: samples [6300, 6900) at 200 Hz.
  const std::size_t hold = 6300, turn_begin = hold + 200, turn_length = 133;  // 0.665 s
  const double angle = 20.0 * std::numbers::pi / 180.0;
  std::vector<double> rates(turn_length);
  for (std::size_t i = 0; i < turn_length; ++i) {
    const double tau = (static_cast<double>(i) + 0.5) / static_cast<double>(turn_length);
    rates[i] = angle * 6.0 * tau * (1.0 - tau) * truth.rate / turn_length;  // rad/s
  }
  turn_about_the_vertical(truth, log, hold, turn_begin, rates);
  const CalibrationReport r = fusegraph::calib::calibrate_imu(log, synthetic::options_for(truth));
  ASSERT_EQ(r.dropped.size(), 1u);
  EXPECT_LE(r.dropped[0].begin_s, turn_begin / truth.rate);
  EXPECT_GE(r.dropped[0].end_s, (turn_begin + turn_length) / truth.rate);
  EXPECT_NE(r.dropped[0].reason.find("the gyro moved"), std::string::npos) << r.dropped[0].reason;
  expect_recovered(truth.gyro, r.calibration.gyroscope, 1.0, 1e-3, "gyro, turn in a rest");
  expect_recovered(truth.accel, r.calibration.accelerometer, truth.gravity, 1e-4,
                   "accel, turn in a rest");
}

// Issue 16 item 1: a slow, steady turn (3 °/s about the vertical for 2 s) has a low variance, so
// no detector sees it, and its interval's gyro mean is 49 counts off. Least squares over the 37
// intervals would move the offsets by 1.3 counts; the Huber fit weighs that interval down.
TEST(CalibSynthetic, ASteadyTurnInsideARestDoesNotBiasTheGyroOffsets) {
  const synthetic::Truth truth = synthetic::triad_truth();
  fusegraph::calib::ImuLog log = synthetic::generate(truth);
  const double steady = 3.0 * std::numbers::pi / 180.0;
  std::vector<double> rates(500, steady);  // 2.5 s at 200 Hz, with 0.25 s ramps at both ends
  for (int i = 0; i < 50; ++i) {
    rates[static_cast<std::size_t>(i)] = steady * (i + 0.5) / 50.0;
    rates[static_cast<std::size_t>(499 - i)] = steady * (i + 0.5) / 50.0;
  }
  turn_about_the_vertical(truth, log, 6300, 6350, rates);
  const CalibrationReport r = fusegraph::calib::calibrate_imu(log, synthetic::options_for(truth));
  expect_recovered(truth.gyro, r.calibration.gyroscope, 1.0, 1e-3, "gyro, steady turn");
}

// Issue 16 item 3: the nominal gyro gain had to be within 0.8–1.47× of the truth; ×0.5, ×2, deg/s
// given for rad/s (×1/57.3) or no datasheet value at all failed with "found N usable rotations".
// The gains are now initialised from the data when the nominal cannot explain the rotations.
TEST(CalibSynthetic, GyroGainsAreFoundFromTheDataWhateverTheNominal) {
  const synthetic::Truth truth = synthetic::triad_truth();
  const fusegraph::calib::ImuLog log = synthetic::generate(truth);
  for (const double factor : {0.5, 2.0, 180.0 / std::numbers::pi, 0.0}) {
    auto o = synthetic::options_for(truth);
    if (factor == 0.0) {
      o.gyro_nominal.clear();  // no datasheet value
    } else {
      for (std::size_t j = 0; j < o.gyro_nominal.size(); ++j) {
        o.gyro_nominal[j] = truth.gyro[j].gain / factor;
      }
    }
    const CalibrationReport r = fusegraph::calib::calibrate_imu(log, o);
    const std::string what = "gyro, nominal / " + std::to_string(factor);
    expect_recovered(truth.gyro, r.calibration.gyroscope, 1.0, 1e-3, what.c_str());
    EXPECT_EQ(r.gyro_fit.transitions_rejected, 0) << what;
  }
}

// The gyro-quiet test must not fail an integer gyro whose noise is below one count: it reads
// constant at rest, and a zero rest variance was an error ("the initial static period has zero
// variance"). Its quiet threshold is then one count's quantisation variance.
TEST(CalibSynthetic, AnIntegerGyroThatReadsConstantAtRestStillCalibrates) {
  synthetic::Truth truth = synthetic::triad_truth();
  truth.gyro_noise = 1e-5;  // 0.01 counts: rounded away
  fusegraph::calib::ImuLog log = synthetic::generate(truth);
  for (auto& channel : log.gyro) {
    for (double& v : channel) v = std::round(v);
  }
  const CalibrationReport r = fusegraph::calib::calibrate_imu(log, synthetic::options_for(truth));
  for (std::size_t j = 0; j < truth.gyro.size(); ++j) {
    const auto& c = r.calibration.gyroscope.channels[j];
    EXPECT_LT(std::fabs(c.gain / truth.gyro[j].gain - 1.0), 1e-3) << "channel " << j;
    EXPECT_LT(std::fabs(c.offset - truth.gyro[j].offset), 1.0) << "channel " << j;  // 1 count
  }
}
