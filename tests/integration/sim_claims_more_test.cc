// The seed's claims C2–C4 (ALGORITHM §8.2) on the shipped scenarios (configs/scenarios, 300 s at
// 200 Hz, seed 1, SI triad layout) with the pipelines of configs/experiments, run by the real
// `fusegraph compare` and scored by the evaluation library (eval::evaluate_trial) plus per-sample
// figures read from the estimate files. C1 is sim_claims_test.cc, C9 tests/plugins/hybrid_filter/
// hybrid_stability_test.cc. Tolerances: the value measured when the test was written (printed by
// each test) with the margin stated beside it; docs/RESULTS.md shows the same experiments.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <numbers>

#include "claims_util.hpp"
#include "fusegraph/eval/trial.hpp"

namespace fusegraph::sim {
namespace {

using testing::Columns;
using testing::estimate_path;
using testing::runs_where;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? std::nan("") : v[v.size() / 2];
}

constexpr std::size_t kStartUp = 2000;  // 10 s of start-up at 200 Hz, left out of C2's figures

double trace2(const Columns& c, const char* a, const char* b, std::size_t i) {
  return c[a][i] + c[b][i];
}

// Mean NIS at the updates (γ_θ = 1) after the start-up whose true label is `quasi_static`.
double mean_nis_at_updates(const Columns& c, const Columns& truth, bool quasi_static) {
  eval::NisStatistics s;
  for (std::size_t i = kStartUp; i < truth.rows(); ++i) {
    if (c["gamma_theta"][i] > 0.5 && (truth["quasi_static"][i] > 0.5) == quasi_static) {
      s.add(c["nis"][i]);
    }
  }
  return s.mean();
}

// Every span without an update (γ_θ = 0, at least 0.1 s) against the sample before it: trace P_θ
// at its end, and trace S at the first update after it.
struct GapGrowth {
  std::vector<double> p, s;
};

GapGrowth gap_growth(const Columns& c) {
  const std::size_t n = c.rows();
  GapGrowth g;
  for (const auto& [b, e] :
       runs_where(n, [&](std::size_t i) { return c["gamma_theta"][i] < 0.5; })) {
    if (b < kStartUp || e >= n || e - b < 20) continue;
    g.p.push_back(trace2(c, "P_theta.00", "P_theta.11", e - 1) /
                  trace2(c, "P_theta.00", "P_theta.11", b - 1));
    g.s.push_back(trace2(c, "S.00", "S.11", e) / trace2(c, "S.00", "S.11", b - 1));
  }
  return g;
}

// The relative spread (max − min) / min of trace(a, b) after the start-up.
double relative_spread(const Columns& c, const char* a, const char* b) {
  double lo = 1e300, hi = 0;
  for (std::size_t i = kStartUp; i < c.rows(); ++i) {
    lo = std::min(lo, trace2(c, a, b, i));
    hi = std::max(hi, trace2(c, a, b, i));
  }
  return (hi - lo) / lo;
}

// ALGORITHM §8.2 C2: innovation covariance S = P_θ⁻ + R_θ and NIS, hybrid vs the standard KF (B2)
// on the fast walk with impacts. Claimed: the hybrid's covariance grows while QRI = 0 (saw-tooth),
// NIS ≈ 2 at its accepted samples; B2's S nearly constant, its NIS ≫ 2 during dynamics.
TEST(SimClaimsMore, C2HybridCovarianceSawToothAndNisAgainstTheStandardKf) {
  testing::TempDir dir("c2");
  const testing::ScenarioComparison run =
      testing::compare_on_shipped_scenario(dir, "fast_walk_impacts", {"hybrid", "standard_kf"});
  ASSERT_EQ(run.exit_status, 0);
  const std::string hybrid_file = estimate_path(run.out, "hybrid", "fast_walk_impacts");
  const std::string kf_file = estimate_path(run.out, "standard_kf", "fast_walk_impacts");
  const eval::TrialResult hybrid = eval::evaluate_trial(hybrid_file, run.sim.truth_path);
  const eval::TrialResult kf = eval::evaluate_trial(kf_file, run.sim.truth_path);

  const Columns truth(run.sim.truth_path, {"quasi_static"});
  const std::vector<std::string> cols = {"gamma_theta", "nis",  "P_theta.00",
                                         "P_theta.11",  "S.00", "S.11"};
  const Columns h(hybrid_file, cols), k(kf_file, cols);
  ASSERT_EQ(h.rows(), truth.rows());
  ASSERT_EQ(k.rows(), truth.rows());
  const double hybrid_nis_qs = mean_nis_at_updates(h, truth, true);
  const double hybrid_nis_dyn = mean_nis_at_updates(h, truth, false);
  const double kf_nis_qs = mean_nis_at_updates(k, truth, true);
  const double kf_nis_dyn = mean_nis_at_updates(k, truth, false);
  const GapGrowth growth = gap_growth(h);
  const std::vector<double>& p_growth = growth.p;
  const std::vector<double>& s_growth = growth.s;
  // B2: relative spread of trace P_θ and trace S after the start-up.
  const double kf_p_spread = relative_spread(k, "P_theta.00", "P_theta.11");
  const double kf_s_spread = relative_spread(k, "S.00", "S.11");
  const double hybrid_s_spread = relative_spread(h, "S.00", "S.11");
  std::printf(
      "C2 mean NIS at updates: hybrid %.3f (true quasi-static %.3f, dynamic %.2f), standard KF "
      "%.2f (quasi-static %.3f, dynamic %.2f)\n",
      hybrid.nis.mean(), hybrid_nis_qs, hybrid_nis_dyn, kf.nis.mean(), kf_nis_qs, kf_nis_dyn);
  // Measured 631.9 vs 7.67 (82×); asked: 20×.
  EXPECT_GT(kf.nis.mean(), 20.0 * hybrid.nis.mean());
  // B2's NIS ≫ 2 during dynamics: measured 903 (3.59 when quasi-static); asked > 100 and > 20×.
  EXPECT_GT(kf_nis_dyn, 100.0);
  EXPECT_GT(kf_nis_dyn, 20.0 * kf_nis_qs);
  // The hybrid at truly quasi-static updates: measured 0.80 — below 2, i.e. conservative (R_θ
  // carries the σ_qs allowance); the claimed ≈ 2 holds only within [0.4, 2] here. Its overall 7.7
  // comes from the false accepts at the onset of dynamics (measured 58.9 there).
  EXPECT_GT(hybrid_nis_qs, 0.4);
  EXPECT_LT(hybrid_nis_qs, 2.0);

  ASSERT_GT(p_growth.size(), 200u);  // measured 313 gaps
  std::printf(
      "C2 hybrid gaps %zu: trace P growth median %.4f min %.4f, trace S growth median %.5f min "
      "%.5f; relative spread of trace S: hybrid %.3e, KF %.3e; KF trace P %.3e\n",
      p_growth.size(), median(p_growth), *std::min_element(p_growth.begin(), p_growth.end()),
      median(s_growth), *std::min_element(s_growth.begin(), s_growth.end()), hybrid_s_spread,
      kf_s_spread, kf_p_spread);
  // Saw-tooth: trace P_θ grows in every gap (measured 313 gaps, min ×1.043, median ×1.272);
  // asked: every gap > ×1.01, median > ×1.15. S grows too, but only by ~0.4 % (median ×1.0039,
  // min ×1.00096): R_θ ≈ 1e-4 rad² per axis dominates it; asked: every gap grows.
  EXPECT_GT(*std::min_element(p_growth.begin(), p_growth.end()), 1.01);
  EXPECT_GT(median(p_growth), 1.15);
  EXPECT_GT(*std::min_element(s_growth.begin(), s_growth.end()), 1.0);
  // B2's covariance is constant after the start-up (measured relative spread 1.5e-4 of P_θ);
  // asked < 1e-3, and the hybrid's S spread (measured 8.4e-2) more than 10× B2's (2.9e-4).
  EXPECT_LT(kf_p_spread, 1e-3);
  EXPECT_GT(hybrid_s_spread, 10.0 * kf_s_spread);
}

// ALGORITHM §8.2 C3: gyro compensation on the thermal ramp (gyro bias drifting with a 10 °C
// warm-up). x̂_d of the hybrid (F2, seed forgetting) against the true E_12(θ)·b, after 10 s; B3
// (configs/experiments/gated_no_drift, x̂_d ≡ 0) gives the uncompensated error.
TEST(SimClaimsMore, C3DriftEstimateTracksTheTrueEulerRateDrift) {
  testing::TempDir dir("c3");
  const testing::ScenarioComparison run =
      testing::compare_on_shipped_scenario(dir, "thermal_ramp", {"hybrid", "gated_no_drift"});
  ASSERT_EQ(run.exit_status, 0);
  const SimulationResult& sim = run.sim;
  const std::string& out = run.out;
  const testing::TrueDrift truth = testing::true_drift(sim.truth_path);
  auto drift_rmse = [&](const std::string& pipeline) {
    const Columns c(estimate_path(out, pipeline, "thermal_ramp"), {"drift.0", "drift.1"});
    EXPECT_EQ(c.rows(), truth.roll_rate.size());
    eval::RunningRms rms;
    for (const double e : testing::drift_errors(c, truth, 2000)) rms.add(e);
    return rms.rms();
  };
  const double compensated = drift_rmse("hybrid"), uncompensated = drift_rmse("gated_no_drift");
  const double hybrid_incl =
      eval::evaluate_trial(estimate_path(out, "hybrid", "thermal_ramp"), sim.truth_path)
          .errors.inclination.rms();
  const double b3_incl =
      eval::evaluate_trial(estimate_path(out, "gated_no_drift", "thermal_ramp"), sim.truth_path)
          .errors.inclination.rms();
  std::printf(
      "C3 x̂_d RMSE %.3e rad/s, uncompensated %.3e; inclination RMSE hybrid %.3f°, B3 %.3f°\n",
      compensated, uncompensated, hybrid_incl * 180 / std::numbers::pi,
      b3_incl * 180 / std::numbers::pi);
  // Measured 7.02e-3 rad/s (toy 1–3e-3; with forgetting off 1.2e-3, see C7); asked < 8.5e-3.
  EXPECT_LT(compensated, 8.5e-3);
  // Measured 0.40 of the uncompensated 1.78e-2 rad/s; asked < 0.5.
  EXPECT_LT(compensated, 0.5 * uncompensated);
  // What compensation buys in angle: measured 0.526° vs 4.41° (1/8.4); asked < 1/4.
  EXPECT_LT(hybrid_incl, b3_incl / 4.0);
}

// ALGORITHM §8.2 C4: fault detection (the gravity monitor's QRI) against the true quasi-static
// labels, with the default 50 ms debounce and without it. Claimed (toy): precision 0.85 → 0.999
// with debounce, recall 1.0 → 0.94.
TEST(SimClaimsMore, C4QriPrecisionAndRecallWithAndWithoutDebounce) {
  testing::TempDir dir("c4");
  const SimulationResult fast = testing::simulate_shipped_scenario("fast_walk_impacts", dir.str());
  const SimulationResult slow = testing::simulate_shipped_scenario("slow_walk", dir.str());
  struct Scores {
    double precision, recall, latency;  // latency: mean s from a true onset to QRI = 1
  };
  auto score = [&](const std::string& out, const SimulationResult& sim, const std::string& rec) {
    const std::string file = estimate_path(out, "hybrid", rec);
    const eval::TrialResult r = eval::evaluate_trial(file, sim.truth_path);
    const Columns qri(file, {"qri"});
    const Columns truth(sim.truth_path, {"quasi_static"});
    const auto phases =
        runs_where(truth.rows(), [&](std::size_t i) { return truth["quasi_static"][i] > 0.5; });
    double delay = 0;
    int counted = 0;
    for (const auto& [b, e] : phases) {
      if (b == 0) continue;  // the run starts quasi-static
      std::size_t i = b;
      while (i < e && qri["qri"][i] < 0.5) ++i;
      if (i < e) delay += static_cast<double>(i - b) / 200.0, ++counted;
    }
    return Scores{r.qri.precision(), r.qri.recall(), delay / counted};
  };
  const std::vector<std::string> recs = {fast.raw_path, slow.raw_path};
  ASSERT_EQ(testing::run_fusegraph(testing::compare_arguments({"hybrid"}, recs, dir.file("d"))), 0);
  ASSERT_EQ(testing::run_fusegraph(testing::compare_arguments({"hybrid"}, recs, dir.file("n"),
                                                              {"monitor.debounce_s=0"})),
            0);
  const Scores fast_d = score(dir.file("d"), fast, "fast_walk_impacts");
  const Scores slow_d = score(dir.file("d"), slow, "slow_walk");
  const Scores fast_n = score(dir.file("n"), fast, "fast_walk_impacts");
  const Scores slow_n = score(dir.file("n"), slow, "slow_walk");
  for (const auto& [name, s] : {std::pair{"fast, debounce", fast_d},
                                {"slow, debounce", slow_d},
                                {"fast, none", fast_n},
                                {"slow, none", slow_n}}) {
    std::printf("C4 %s: precision %.4f recall %.4f latency %.4f s\n", name, s.precision, s.recall,
                s.latency);
  }
  // Debounced (default): measured precision 0.884 / 0.929 (fast / slow walk), recall 0.953 /
  // 0.995; asked precision > 0.85 / 0.90, recall > 0.93 / 0.98.
  EXPECT_GT(fast_d.precision, 0.85);
  EXPECT_GT(slow_d.precision, 0.90);
  EXPECT_GT(fast_d.recall, 0.93);
  EXPECT_GT(slow_d.recall, 0.98);
  // Without debounce: measured recall 1.000 and precision 0.715 / 0.831 (0.17 / 0.10 lower);
  // asked recall > 0.995 and precision at least 0.05 below the debounced one.
  EXPECT_GT(fast_n.recall, 0.995);
  EXPECT_GT(slow_n.recall, 0.995);
  EXPECT_LT(fast_n.precision, fast_d.precision - 0.05);
  EXPECT_LT(slow_n.precision, slow_d.precision - 0.05);
  // Detection latency from each true quasi-static onset: measured 0.014 / 0.005 s with the 50 ms
  // debounce and 0 without (the monitor's test already passes while the dynamic acceleration
  // fades out before the label changes, ALGORITHM §8.1 transition 0.1 s). Asked: the debounce
  // makes it later, and it stays under 0.05 s.
  EXPECT_GT(fast_d.latency, fast_n.latency);
  EXPECT_GT(slow_d.latency, slow_n.latency);
  EXPECT_LT(fast_d.latency, 0.05);
  EXPECT_LT(slow_d.latency, 0.05);
}

}  // namespace
}  // namespace fusegraph::sim
