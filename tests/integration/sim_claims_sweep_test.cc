// The seed's claims C5, C7, C8 (ALGORITHM §8.2) on the shipped scenarios (configs/scenarios,
// 300 s at 200 Hz, seed 1, SI triad layout) with the pipelines of configs/experiments, through
// `fusegraph compare` and the evaluation library. Tolerances: the value measured when the test was
// written (printed by each test) with the margin stated beside it; docs/RESULTS.md shows the same
// experiments (scripts/experiments).
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <numbers>

#include "claims_util.hpp"
#include "fusegraph/eval/trial.hpp"

namespace fusegraph::sim {
namespace {

using testing::Columns;
using testing::estimate_path;

constexpr double kDeg = 180.0 / std::numbers::pi;

double inclination_rmse_deg(const std::string& estimate, const std::string& truth) {
  return eval::evaluate_trial(estimate, truth).errors.inclination.rms() * kDeg;
}

// ALGORITHM §8.2 C5: mean covariance against mean QRI over a sweep of the quasi-static fraction
// λ_qs (slow walk, λ_qs = 0.2 … 0.8, the sweep of scripts/experiments). Claimed: monotone decrease;
// the toy's fit gave mean trace P_θ ∝ mean(QRI)^−0.71 (i.i.d. theory: between −0.5 and −1).
TEST(SimClaimsSweep, C5MeanCovarianceFallsWithMeanQriWithTheMeasuredExponent) {
  testing::TempDir dir("c5");
  std::vector<std::string> recordings, names;
  for (int percent = 20; percent <= 80; percent += 10) {
    names.push_back("lqs_" + std::to_string(percent));
    recordings.push_back(
        testing::simulate_shipped_scenario("slow_walk", dir.str(), [&](Scenario& s) {
          s.name = names.back();
          s.walking.quasi_static_fraction = percent / 100.0;
        }).raw_path);
  }
  const std::string out = dir.file("out");
  ASSERT_EQ(testing::run_fusegraph(testing::compare_arguments({"hybrid"}, recordings, out)), 0);
  std::vector<double> log_qri, log_p;
  for (const std::string& name : names) {
    const Columns c(estimate_path(out, "hybrid", name), {"qri", "P_theta.00", "P_theta.11"});
    double qri = 0, p = 0;
    for (std::size_t i = 0; i < c.rows(); ++i) {
      qri += c["qri"][i];
      p += c["P_theta.00"][i] + c["P_theta.11"][i];
    }
    qri /= static_cast<double>(c.rows());
    p /= static_cast<double>(c.rows());
    std::printf("C5 %s: mean QRI %.4f, mean trace P_theta %.4e rad^2\n", name.c_str(), qri, p);
    if (!log_p.empty()) {
      EXPECT_GT(std::log(qri), log_qri.back()) << name;  // more quasi-static, more accepts
      // Monotone: measured steps of −12 % (0.7 → 0.8) to −27 %; asked: each step at least −5 %.
      EXPECT_LT(std::log(p), log_p.back() + std::log(0.95)) << name;
    }
    log_qri.push_back(std::log(qri));
    log_p.push_back(std::log(p));
  }
  const double exponent = testing::fitted_slope(log_qri, log_p);
  std::printf("C5 fitted exponent: mean trace P_theta ∝ mean(QRI)^%.3f\n", exponent);
  // Measured −1.34: steeper than the toy's −0.71 and outside the i.i.d. band [−1, −0.5]
  // (the QRI of a gait is periodic, not i.i.d.). Asked: within ±0.25 of the measured value.
  EXPECT_GT(exponent, -1.34 - 0.25);
  EXPECT_LT(exponent, -1.34 + 0.25);
}

// Mean |x̂_d − E_12·b| (rad/s) over [jump + from, jump + to] s after each bias jump of the truth.
double drift_error_after_jumps(const std::string& estimate, const std::string& truth_path,
                               double from, double to) {
  const Columns b(truth_path, {"bias_x", "bias_y", "bias_z"});
  const Columns e(estimate, {"drift.0", "drift.1"});
  const testing::TrueDrift d = testing::true_drift(truth_path);
  double sum = 0;
  std::size_t count = 0, jumps = 0;
  const std::size_t n = b.rows();
  for (std::size_t j = 1; j < n; ++j) {
    const double step =
        std::hypot(b["bias_x"][j] - b["bias_x"][j - 1], b["bias_y"][j] - b["bias_y"][j - 1],
                   b["bias_z"][j] - b["bias_z"][j - 1]);
    if (step < 1e-3) continue;  // the random walk moves ~1e-5 rad/s per sample; jumps are ~0.02
    ++jumps;
    for (std::size_t i = j + static_cast<std::size_t>(from * 200);
         i < std::min(n, j + static_cast<std::size_t>(to * 200)); ++i) {
      sum += std::hypot(e["drift.0"][i] - d.roll_rate[i], e["drift.1"][i] - d.pitch_rate[i]);
      ++count;
    }
  }
  EXPECT_GE(jumps, 5u) << "bias_jumps has 6 jumps in 300 s";
  return sum / static_cast<double>(count);
}

// ALGORITHM §8.2 C7: the forgetting factor on (seed, γ_f at every QRI 0→1) against off, on the
// bias-jump scenario (jumps in dynamic phases) and on the thermal ramp (no jumps). Claimed: with
// jumps forgetting lowers the angle error (toy 0.2° vs 2.4°); without jumps it costs drift
// accuracy.
TEST(SimClaimsSweep, C7ForgettingRecoversFromBiasJumpsAndCostsDriftAccuracyWithout) {
  testing::TempDir dir("c7");
  const SimulationResult jumps = testing::simulate_shipped_scenario("bias_jumps", dir.str());
  const SimulationResult ramp = testing::simulate_shipped_scenario("thermal_ramp", dir.str());
  const std::vector<std::string> recs = {jumps.raw_path, ramp.raw_path};
  const std::string on = dir.file("on"), off = dir.file("off");
  ASSERT_EQ(testing::run_fusegraph(
                testing::compare_arguments({"hybrid"}, recs, on, {"hybrid.forgetting=seed"})),
            0);
  ASSERT_EQ(testing::run_fusegraph(
                testing::compare_arguments({"hybrid"}, recs, off, {"hybrid.forgetting=none"})),
            0);
  const std::string jumps_on = estimate_path(on, "hybrid", "bias_jumps");
  const std::string jumps_off = estimate_path(off, "hybrid", "bias_jumps");
  const double incl_on = inclination_rmse_deg(jumps_on, jumps.truth_path);
  const double incl_off = inclination_rmse_deg(jumps_off, jumps.truth_path);
  const double after_on = drift_error_after_jumps(jumps_on, jumps.truth_path, 2, 10);
  const double after_off = drift_error_after_jumps(jumps_off, jumps.truth_path, 2, 10);
  auto ramp_drift_rmse = [&](const std::string& out) {
    const Columns c(estimate_path(out, "hybrid", "thermal_ramp"), {"drift.0", "drift.1"});
    const testing::TrueDrift d = testing::true_drift(ramp.truth_path);
    eval::RunningRms rms;
    for (const double e : testing::drift_errors(c, d, 2000)) rms.add(e);
    return rms.rms();
  };
  const double ramp_on = ramp_drift_rmse(on), ramp_off = ramp_drift_rmse(off);
  std::printf(
      "C7 bias jumps: inclination RMSE on %.3f° off %.3f°; drift error 2-10 s after a jump on "
      "%.4f off %.4f rad/s\nC7 thermal ramp: x̂_d RMSE on %.3e off %.3e rad/s\n",
      incl_on, incl_off, after_on, after_off, ramp_on, ramp_off);
  // Measured 0.638° vs 1.078° (0.59); asked < 0.8×.
  EXPECT_LT(incl_on, 0.8 * incl_off);
  // Re-convergence: measured 0.0124 vs 0.0319 rad/s in the 2–10 s after a jump (0.39); asked <
  // 0.6×.
  EXPECT_LT(after_on, 0.6 * after_off);
  // Trade-off without jumps: measured 7.02e-3 (on) vs 1.22e-3 rad/s (off, the toy's 1.2e-3: x̂_d
  // follows the ramp); asked off < 2e-3 and on > 3× off.
  EXPECT_LT(ramp_off, 2e-3);
  EXPECT_GT(ramp_on, 3.0 * ramp_off);
}

// ALGORITHM §8.2 C8: gyros against accelerometers on the slow walk: B0 (gyro-only integration)
// against B1 (accelerometer-only tilt) against the hybrid. Claimed: B0 drifts without bound; B1
// is unbiased when quasi-static but corrupted by the dynamic acceleration.
TEST(SimClaimsSweep, C8GyroOnlyDriftsAccelOnlyIsCorruptedByDynamicsFusedIsBest) {
  testing::TempDir dir("c8");
  const testing::ScenarioComparison run =
      testing::compare_on_shipped_scenario(dir, "slow_walk", {"gyro_only", "accel_only", "hybrid"});
  ASSERT_EQ(run.exit_status, 0);
  const SimulationResult& sim = run.sim;
  const std::string& out = run.out;
  const auto slow_walk_rmse_deg = [&](const std::string& pipeline) {
    return inclination_rmse_deg(estimate_path(out, pipeline, "slow_walk"), sim.truth_path);
  };
  const double b0 = slow_walk_rmse_deg("gyro_only");
  const double b1 = slow_walk_rmse_deg("accel_only");
  const double fused = slow_walk_rmse_deg("hybrid");
  // Per-sample inclination errors (eval::broad_error) split by time and by the true label.
  const Columns truth(sim.truth_path, {"qw", "qx", "qy", "qz", "quasi_static"});
  auto split = [&](const std::string& pipeline) {
    const Columns e(estimate_path(out, pipeline, "slow_walk"),
                    {"quaternion.w", "quaternion.x", "quaternion.y", "quaternion.z"});
    EXPECT_EQ(e.rows(), truth.rows());
    eval::RunningRms first, later, quasi_static, dynamic;
    const std::size_t n = truth.rows(), ten_s = std::size_t{10} * 200;
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Quaterniond q(e["quaternion.w"][i], e["quaternion.x"][i], e["quaternion.y"][i],
                                 e["quaternion.z"][i]);
      const Eigen::Quaterniond t(truth["qw"][i], truth["qx"][i], truth["qy"][i], truth["qz"][i]);
      const double err = eval::broad_error(q, t).inclination * kDeg;
      if (i < ten_s) first.add(err);
      if (i >= 2 * ten_s && i < 3 * ten_s) later.add(err);
      (truth["quasi_static"][i] > 0.5 ? quasi_static : dynamic).add(err);
    }
    return std::array<double, 4>{first.rms(), later.rms(), quasi_static.rms(), dynamic.rms()};
  };
  const auto g = split("gyro_only"), a = split("accel_only");
  std::printf(
      "C8 inclination RMSE: B0 %.2f°, B1 %.3f°, hybrid %.3f°\nC8 B0 0-10 s %.2f°, 20-30 s "
      "%.2f°; B1 quasi-static %.3f° dynamic %.3f°\n",
      b0, b1, fused, g[0], g[1], a[2], a[3]);
  // Ordering: measured 84.1° > 5.29° > 0.370° (ratios 16 and 14); asked 5× each.
  EXPECT_GT(b0, 5.0 * b1);
  EXPECT_GT(b1, 5.0 * fused);
  // B0 drifts: RMSE 9.01° over 0–10 s, 36.2° over 20–30 s (×4.0; an error growing linearly with
  // time gives ×4.4, before it wraps past 90°); asked > 3×.
  EXPECT_GT(g[1], 3.0 * g[0]);
  // B1 is good when quasi-static and bad in the dynamic phases: measured 0.143° against 8.38°
  // (×58); asked quasi-static under 0.3°, dynamic > 20× quasi-static.
  EXPECT_GT(a[3], 20.0 * a[2]);
  EXPECT_LT(a[2], 0.3);
}

}  // namespace
}  // namespace fusegraph::sim
