// The hybrid filter on generated gait data with known labels and attitude (ALGORITHM §8.1, §8.2
// C1, C3, C4): QRI precision/recall, hybrid vs standard KF accuracy, drift tracking, bad input,
// initialisation from rest.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>
#include <vector>

#include "fusegraph/math/rotation.hpp"
#include "fusegraph/math/sample_clock.hpp"
#include "gravity_monitor.hpp"
#include "hybrid_gait_input.hpp"
#include "hybrid_orientation_estimator.hpp"
#include "hybrid_sim.hpp"

namespace fusegraph::hybrid {
namespace {

using test::GaitSample;
using test::GaitScenario;

struct RunResult {
  double rmse_deg = 0.0;  // inclination RMSE after the first 5 s
  double precision = 0.0, recall = 0.0;
  double drift_rmse = 0.0;  // rad/s, Euler-rate drift vs E_12·b (after 20 s)
  std::int64_t nan_outputs = 0;
};

GravityMonitorConfig monitor_for(const GaitScenario& s) {
  GravityMonitorConfig c = GravityMonitorConfig::seed();
  c.gravity = s.gravity;
  c.sigma_norm = s.sigma_accel;
  c.debounce_s = 0.05;
  c.gyro_gate = 1.5;
  return c;
}

HybridConfig hybrid_for(const GaitScenario& s, HybridMode mode) {
  HybridConfig c;
  c.mode = mode;
  c.angle.gravity = s.gravity;
  c.angle.sigma_accel = Eigen::Matrix3d::Identity() * s.sigma_accel * s.sigma_accel;
  c.angle.sigma_gyro = Eigen::Matrix3d::Identity() * s.sigma_gyro * s.sigma_gyro;
  c.window_s = 0.5;  // N = 100 samples at 200 Hz (§5.7)
  c.min_window_s = 0.125;
  c.drift.q_d = s.drift_q;  // the scenario's ramp needs q_d at the top of §5.7's range
  return c;
}

RunResult run(const std::vector<GaitSample>& data, const GaitScenario& s, const HybridConfig& hc,
              bool corrupt = false) {
  GravityMonitor f1(monitor_for(s));
  SampleClock clock;  // the monitor's time (the estimator keeps its own)
  HybridOrientationEstimator est(hc);
  if (hc.init_rest_s == 0.0) est.initialize(data[0].euler, Eigen::Vector3d::Zero());
  RunResult r;
  double sq = 0.0, dsq = 0.0;
  int count = 0, dcount = 0, tp = 0, fp = 0, fn = 0;
  for (std::size_t k = 0; k < data.size(); ++k) {
    const GaitSample& d = data[k];
    HybridInput in = gait_input(d);
    if (corrupt && k % 97 == 0) in.accel(k % 3) = std::numeric_limits<double>::quiet_NaN();
    if (corrupt && k % 389 == 0) in.gyro(1) = std::numeric_limits<double>::infinity();
    clock.tick(d.t);
    const auto& m = f1.step(in.accel, &in.gyro, clock.dt(), clock.median_dt());
    in.qri = m.qri;
    in.gamma_f = m.gamma_f;
    const auto& o = est.step(in);
    const bool finite = o.euler.allFinite() && o.quaternion.allFinite() && o.p_theta.allFinite() &&
                        o.p_drift.allFinite() && o.s.allFinite();
    r.nan_outputs += !finite;
    tp += m.qri && d.quasi_static;
    fp += m.qri && !d.quasi_static;
    fn += !m.qri && d.quasi_static;
    if (d.t < 5.0) continue;
    const Eigen::Quaterniond q(o.quaternion(0), o.quaternion(1), o.quaternion(2), o.quaternion(3));
    const double err = test::inclination_error_deg(q, d.q);
    sq += err * err;
    ++count;
    if (d.t >= 20.0 && hc.mode == HybridMode::kHybrid) {
      const Eigen::Vector2d truth = rotation::euler_rate_rows_12<double>(d.euler) * d.bias;
      dsq += (o.drift - truth).squaredNorm() / 2.0;
      ++dcount;
    }
  }
  r.rmse_deg = std::sqrt(sq / count);
  r.precision = tp / double(tp + fp);
  r.recall = tp / double(tp + fn);
  r.drift_rmse = dcount ? std::sqrt(dsq / dcount) : 0.0;
  return r;
}

TEST(HybridScenario, QriPrecisionAndRecallAgainstLabels) {
  GaitScenario s;
  s.duration = 120.0;
  const auto data = generate_gait(s);
  const RunResult r = run(data, s, hybrid_for(s, HybridMode::kHybrid));
  std::printf("QRI precision %.4f recall %.4f\n", r.precision, r.recall);
  EXPECT_GT(r.precision, 0.97);
  EXPECT_GT(r.recall, 0.80);
}

TEST(HybridScenario, HybridBeatsStandardKalmanFilterAndTracksDrift) {
  GaitScenario s;
  s.duration = 120.0;
  const auto data = generate_gait(s);
  const RunResult hybrid = run(data, s, hybrid_for(s, HybridMode::kHybrid));
  const RunResult standard = run(data, s, hybrid_for(s, HybridMode::kStandard));
  HybridConfig seed = hybrid_for(s, HybridMode::kHybrid);
  seed.angle.propagation = Propagation::kEuler;
  const RunResult seed_euler = run(data, s, seed);
  HybridConfig keep = hybrid_for(s, HybridMode::kHybrid);
  keep.drift.forgetting = Forgetting::kNone;
  const RunResult no_forgetting = run(data, s, keep);
  HybridConfig body = keep;
  body.drift.state = DriftState::kBodyBias;
  const RunResult body_bias = run(data, s, body);
  std::printf(
      "inclination RMSE: hybrid %.3f deg, seed Euler update %.3f, no forgetting %.3f, "
      "body-bias F2 %.3f, standard KF %.3f\n",
      hybrid.rmse_deg, seed_euler.rmse_deg, no_forgetting.rmse_deg, body_bias.rmse_deg,
      standard.rmse_deg);
  std::printf("drift RMSE (rad/s): seed forgetting %.2e, no forgetting %.2e, body-bias %.2e\n",
              hybrid.drift_rmse, no_forgetting.drift_rmse, body_bias.drift_rmse);
  for (const RunResult* r : {&hybrid, &seed_euler, &no_forgetting, &body_bias}) {
    EXPECT_LT(r->rmse_deg, 1.0);
    EXPECT_LT(r->rmse_deg, 0.5 * standard.rmse_deg) << "ALGORITHM §8.2 C1";
    EXPECT_EQ(r->nan_outputs, 0);
  }
  EXPECT_EQ(standard.nan_outputs, 0);
  // ALGORITHM §8.2 C3 / C7: without bias jumps, forgetting trusts one window per gait cycle
  // and costs drift accuracy (the trade-off §5.4 describes).
  EXPECT_LT(hybrid.drift_rmse, 1.2e-2);
  EXPECT_LT(no_forgetting.drift_rmse, 5e-3);
  EXPECT_LT(body_bias.drift_rmse, 6e-3);
  EXPECT_LT(no_forgetting.drift_rmse, hybrid.drift_rmse);
}

TEST(HybridScenario, NonFiniteSamplesAreCountedAndNeverPropagate) {
  GaitScenario s;
  s.duration = 30.0;
  const auto data = generate_gait(s);
  HybridConfig hc = hybrid_for(s, HybridMode::kHybrid);
  GravityMonitor f1(monitor_for(s));
  SampleClock clock;
  HybridOrientationEstimator est(hc);
  est.initialize(data[0].euler, Eigen::Vector3d::Zero());
  std::int64_t bad_accel = 0, bad_gyro = 0;
  for (std::size_t k = 0; k < data.size(); ++k) {
    HybridInput in = gait_input(data[k]);
    if (k % 97 == 0) {
      in.accel(k % 3) = std::numeric_limits<double>::quiet_NaN();
      ++bad_accel;
    }
    if (k % 389 == 0) {
      in.gyro(1) = -std::numeric_limits<double>::infinity();
      ++bad_gyro;
    }
    clock.tick(data[k].t);
    const auto& m = f1.step(in.accel, &in.gyro, clock.dt(), clock.median_dt());
    ASSERT_TRUE(std::isfinite(m.g_hat) && std::isfinite(m.s) && std::isfinite(m.innovation));
    in.qri = m.qri;
    in.gamma_f = m.gamma_f;
    const auto& o = est.step(in);
    ASSERT_TRUE(o.euler.allFinite() && o.quaternion.allFinite() && o.p_theta.allFinite() &&
                o.drift.allFinite() && o.p_drift.allFinite() && o.s.allFinite() &&
                std::isfinite(o.nis))
        << "k=" << k;
  }
  EXPECT_EQ(f1.missing(), bad_accel);
  EXPECT_EQ(est.missing_accel(), bad_accel - 1);  // k = 0 has both: the gyro check comes first
  EXPECT_EQ(est.missing_gyro(), bad_gyro);
  const RunResult r = run(data, s, hc, /*corrupt=*/true);
  EXPECT_EQ(r.nan_outputs, 0);
  EXPECT_LT(r.rmse_deg, 1.5);
}

TEST(HybridScenario, InitialisationFromRestEstimatesNoiseBiasAndTilt) {
  GaitScenario s;
  s.duration = 40.0;
  s.rest_start = 5.0;
  s.sigma_accel = 0.05;  // BROAD-like levels (ALGORITHM §13.1), not the configured defaults
  s.sigma_gyro = 3e-3;
  const auto data = generate_gait(s);
  HybridConfig hc = hybrid_for(s, HybridMode::kHybrid);
  hc.angle.sigma_accel = Eigen::Matrix3d::Identity() * 0.0147 * 0.0147;  // §5.7 defaults
  hc.angle.sigma_gyro = Eigen::Matrix3d::Identity() * 1.75e-3 * 1.75e-3;
  hc.init_rest_s = 4.0;
  const int rest_samples = static_cast<int>(4.0 * s.rate);
  HybridOrientationEstimator est(hc);
  for (int k = 0; k < rest_samples; ++k) {
    const HybridInput in = gait_input(data[k], /*qri=*/true);
    EXPECT_EQ(est.step(in).initializing, k < rest_samples - 1) << k;
  }
  EXPECT_FALSE(est.output().initializing);
  EXPECT_EQ(est.rest_windows_rejected(), 0) << "the start-up rest is rest";
  const auto& ac = est.angle_filter().config();
  for (int i = 0; i < 3; ++i) {
    // Sample std of 800 samples: relative SE ≈ 1/sqrt(2·800) = 2.5 %; allow 4 SE.
    EXPECT_NEAR(std::sqrt(ac.sigma_accel(i, i)) / s.sigma_accel, 1.0, 0.1);
    EXPECT_NEAR(std::sqrt(ac.sigma_gyro(i, i)) / s.sigma_gyro, 1.0, 0.1);
  }
  const Eigen::Vector2d bias_truth = rotation::euler_rate_rows_12<double>(data[0].euler) * s.bias0;
  const Eigen::Vector2d drift0 =
      est.drift_filter().euler_rate_drift(rotation::euler_rate_rows_12<double>(est.output().euler));
  EXPECT_LT((drift0 - bias_truth).cwiseAbs().maxCoeff(),
            4.0 * s.sigma_gyro / std::sqrt(800.0) + 4e-4);
  EXPECT_NEAR(est.band()(0), 5.0 * s.sigma_accel / s.gravity,
              0.1 * 5.0 * s.sigma_accel / s.gravity);
  // With the rest estimate the whole run works with no per-trial tuning.
  const RunResult r = run(data, s, hc);
  std::printf("init_from_rest: inclination RMSE %.3f°\n", r.rmse_deg);
  EXPECT_LT(r.rmse_deg, 1.0);
}

// Issue 13 item 7: a log that starts in motion (a walk from the first sample) must not be learnt
// as rest. Every start-up window is rejected (the gait's rates and accelerations are far above the
// rest bounds), and after init_wait_s the filters start from the configured noise with zero bias,
// where learning the walk as rest made the bias the walk's mean rate.
TEST(HybridScenario, AStartInMotionIsNotLearntAsRest) {
  GaitScenario s;
  s.duration = 20.0;
  s.rest_start = 0.0;
  const auto data = generate_gait(s);
  HybridConfig hc = hybrid_for(s, HybridMode::kHybrid);
  hc.init_rest_s = 1.0;
  hc.init_wait_s = 5.0;
  HybridOrientationEstimator est(hc);
  double started = -1.0;
  for (const auto& d : data) {
    const HybridInput in = gait_input(d, /*qri=*/true);
    if (!est.step(in).initializing && started < 0.0) started = d.t;
  }
  EXPECT_TRUE(est.rest_not_found());
  // Windows of 1 s ending at 1, 2, 3, 4 s rejected; the one ending at 5 s gives up.
  EXPECT_EQ(est.rest_windows_rejected(), 4);
  EXPECT_NEAR(started, 5.0, 2.0 / s.rate);
  EXPECT_EQ(est.effective_config().angle.sigma_accel, hc.angle.sigma_accel);
}

// Issue 13 item 5: one gyro sample of 1e154 rad/s emptied 4 000 of 6 000 rows. With the default
// sensor range it is skipped and counted. With the range lifted, a sample of 1e300 rad/s (whose
// norm overflows) turns the state non-finite, and the guard re-initialises it. Either way every
// output stays finite and the tilt is under 1° from 5 s after the spike on (re-acquired at the
// next quasi-static sample).
TEST(HybridScenario, AnAbsurdGyroSampleIsRejectedOrRecoveredFrom) {
  GaitScenario s;
  s.duration = 30.0;
  const auto data = generate_gait(s);
  const std::size_t spike = data.size() / 2;
  const std::pair<double, double> cases[] = {{35.0, 1e154},
                                             {std::numeric_limits<double>::infinity(), 1e300}};
  for (const auto& [range, value] : cases) {
    HybridConfig hc = hybrid_for(s, HybridMode::kHybrid);
    hc.gyro_max = range;
    GravityMonitor f1(monitor_for(s));
    SampleClock clock;
    HybridOrientationEstimator est(hc);
    est.initialize(data[0].euler, Eigen::Vector3d::Zero());
    double worst_after = 0.0;
    for (std::size_t k = 0; k < data.size(); ++k) {
      HybridInput in = gait_input(data[k]);
      if (k == spike) in.gyro(0) = value;
      clock.tick(data[k].t);
      const auto& m = f1.step(in.accel, &in.gyro, clock.dt(), clock.median_dt());
      in.qri = m.qri;
      in.gamma_f = m.gamma_f;
      const auto& o = est.step(in);
      ASSERT_TRUE(o.euler.allFinite() && o.quaternion.allFinite() && o.p_theta.allFinite() &&
                  o.drift.allFinite() && o.p_drift.allFinite() && o.gyro_bias.allFinite())
          << "range " << range << ", k = " << k;
      if (data[k].t > data[spike].t + 5.0) {
        const Eigen::Quaterniond q(o.quaternion(0), o.quaternion(1), o.quaternion(2),
                                   o.quaternion(3));
        worst_after = std::max(worst_after, test::inclination_error_deg(q, data[k].q));
      }
    }
    EXPECT_EQ(est.missing_gyro(), std::isfinite(range) ? 1 : 0) << range;
    EXPECT_EQ(est.state_resets(), std::isfinite(range) ? 0 : 1) << range;
    EXPECT_LT(worst_after, 1.0) << "range " << range;
  }
}

// What a start-up rest measures is state (issue 11): reset() goes back to the configured noise
// levels, and the same log then gives the same estimates again, sample for sample.
TEST(HybridScenario, ResetForgetsWhatTheRestMeasured) {
  GaitScenario s;
  s.duration = 8.0;
  s.rest_start = 5.0;
  s.sigma_accel = 0.05;
  const auto data = generate_gait(s);
  HybridConfig hc = hybrid_for(s, HybridMode::kHybrid);
  hc.angle.sigma_accel = Eigen::Matrix3d::Identity() * 0.0147 * 0.0147;
  hc.init_rest_s = 2.0;
  HybridOrientationEstimator est(hc);
  auto pass = [&] {
    std::vector<Eigen::Vector4d> q;
    for (const auto& d : data) {
      const HybridInput in = gait_input(d, /*qri=*/true);
      q.push_back(est.step(in).quaternion);
    }
    return q;
  };
  const auto first = pass();
  const double learned = est.angle_filter().config().sigma_accel(0, 0);
  EXPECT_NEAR(std::sqrt(learned), s.sigma_accel, 0.1 * s.sigma_accel) << "the rest was measured";
  EXPECT_EQ(est.config().angle.sigma_accel, hc.angle.sigma_accel) << "config() is as configured";
  est.reset();
  EXPECT_EQ(est.angle_filter().config().sigma_accel, hc.angle.sigma_accel);
  EXPECT_EQ(est.effective_config().drift.p0, hc.drift.p0);
  const auto second = pass();
  ASSERT_EQ(first.size(), second.size());
  for (std::size_t k = 0; k < first.size(); ++k) ASSERT_EQ(first[k], second[k]) << k;
}

}  // namespace
}  // namespace fusegraph::hybrid
