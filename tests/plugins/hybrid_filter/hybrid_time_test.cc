// Time from the stamps in the hybrid-filter blocks (issue 10 item 6; DESIGN "Time and
// scheduling"): gravity_monitor, adaptive_window and hybrid_filter integrate each sample's own dt,
// count durations in seconds and windows from the median dt, and handle gaps as documented.
// References: closed forms (a constant rotation is q0 ⊗ exp(ω·elapsed); with E = I the covariance
// grows by elapsed·T̄·(σ_ω² + σ_fl²)), the same durations counted by hand, ramps with known slopes.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "fusegraph/graph.hpp"
#include "fusegraph/io/csv.hpp"
#include "fusegraph/math/rotation.hpp"
#include "fusegraph/math/sample_clock.hpp"
#include "fusegraph_test_support.hpp"
#include "gravity_monitor.hpp"
#include "hybrid_orientation_estimator.hpp"

namespace fusegraph::hybrid {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// Stamps from `t0`: dt = T (1 ± 20 %), 30 % of the samples dropped, and one 0.3 s hole (below
// max_gap_s = 0.5 s: a gap to bridge, not a re-acquisition).
std::vector<double> irregular_stamps(int count, double period, unsigned seed, double t0 = 3.0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.2, 0.2);
  std::bernoulli_distribution keep(0.7);
  std::vector<double> t;
  double clock = t0;
  bool hole = false;
  while (static_cast<int>(t.size()) < count) {
    clock += period * (1.0 + jitter(rng));
    if (!hole && static_cast<int>(t.size()) == count / 2) {
      clock += 0.3;
      hole = true;
    }
    if (t.empty() || keep(rng)) t.push_back(clock);
  }
  return t;
}

TEST(HybridTime, ConstantRotationIntegratesExactlyWithIrregularStamps) {
  // Propagation only (the accelerometer is missing): the attitude after the run is
  // q0 ⊗ exp(ω·(t_last − t_first)) whatever the spacing of the stamps.
  const Eigen::Vector3d omega = 2.5 * Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  const Eigen::Vector3d euler0(0.2, -0.1, 0.4);
  for (HybridMode mode : {HybridMode::kStandard, HybridMode::kHybrid}) {
    HybridConfig c;
    c.mode = mode;
    HybridOrientationEstimator est(c);
    est.initialize(euler0, Eigen::Vector3d::Zero());
    const std::vector<double> t = irregular_stamps(3000, 1.0 / 200.0, 3);
    int gaps = 0;
    for (double stamp : t) {
      HybridInput in;
      in.stamp = stamp;
      in.gyro = omega;
      in.accel = Eigen::Vector3d::Constant(kNan);
      const HybridOutput& o = est.step(in);
      gaps += o.clock == SampleClock::Step::kGap;
    }
    const Eigen::Quaterniond truth = rotation::euler_to_quaternion<double>(euler0) *
                                     rotation::quaternion_exp<double>(omega * (t.back() - t[0]));
    const Eigen::Vector4d q = est.output().quaternion;
    const Eigen::Quaterniond got(q(0), q(1), q(2), q(3));
    EXPECT_LT(got.angularDistance(truth), 1e-10) << "elapsed " << t.back() - t[0] << " s";
    EXPECT_GT(gaps, 300);  // the drops were gaps, bridged with their actual dt
    EXPECT_EQ(est.clock().long_gaps(), 0);
  }
}

TEST(HybridTime, CovarianceGrowsWithTheElapsedTimeNotTheSampleCount) {
  // Level attitude, rotation about the vertical: E(θ̄) = I throughout, so F3's P grows by
  // dt·T̄·(σ_ω² + σ_fl²) per sample: after the run, by (t_last − t_first)·T̄·(σ_ω² + σ_fl²),
  // the same for 30 % dropped samples as for none.
  HybridConfig c;
  c.mode = HybridMode::kStandard;
  const double sw = 2e-3, fl = 0.01, period = 1.0 / 250.0;
  c.angle.sigma_gyro = Eigen::Matrix3d::Identity() * sw * sw;
  c.angle.sigma_floor = fl;
  for (bool drop : {false, true}) {
    HybridOrientationEstimator est(c);
    est.initialize(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    std::mt19937_64 rng(5);
    std::bernoulli_distribution keep(0.7);
    double first = kNan, last = kNan;
    for (int k = 0; k < 5000; ++k) {
      if (drop && k > 5 && !keep(rng)) continue;
      HybridInput in;
      in.stamp = k * period;
      in.gyro = Eigen::Vector3d(0, 0, 0.7);
      in.accel = Eigen::Vector3d::Constant(kNan);
      est.step(in);
      if (std::isnan(first)) first = in.stamp;
      last = in.stamp;
    }
    const double tbar = est.clock().median_dt();
    EXPECT_NEAR(tbar, period, 1e-8 * period);
    const double expected = c.angle.p0 + (last - first) * tbar * (sw * sw + fl * fl);
    EXPECT_NEAR(est.output().p_theta(0, 0), expected, 1e-12 * expected) << drop;
    EXPECT_NEAR(est.output().p_theta(1, 1), expected, 1e-12 * expected);
    EXPECT_NEAR(est.output().p_theta(0, 1), 0.0, 1e-18);
  }
}

TEST(HybridTime, BadStampsAreSkippedAndCounted) {
  HybridConfig c;
  c.mode = HybridMode::kStandard;
  HybridOrientationEstimator est(c);
  est.initialize(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  HybridInput in;
  in.gyro = Eigen::Vector3d(0, 0, 1.0);
  in.accel = Eigen::Vector3d::Constant(kNan);
  const double stamps[] = {0.0, 0.005, 0.010, 0.010, 0.004, kNan, 0.015, 0.020};
  for (double s : stamps) {
    in.stamp = s;
    est.step(in);
  }
  EXPECT_EQ(est.clock().repeated(), 1);
  EXPECT_EQ(est.clock().backward(), 1);
  EXPECT_EQ(est.clock().non_finite(), 1);
  // Integrated over 0 → 0.020 s exactly: yaw = 0.02 rad.
  EXPECT_NEAR(est.angle_filter().euler()(2), 0.020, 1e-12);
}

TEST(HybridTime, LongGapReacquiresTheTiltWithTheInitialCovariance) {
  for (HybridMode mode : {HybridMode::kStandard, HybridMode::kHybrid}) {
    HybridConfig c;
    c.mode = mode;
    c.max_gap_s = 0.5;
    HybridOrientationEstimator est(c);
    est.initialize(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    const Eigen::Vector3d level(0, 0, 9.80665);
    HybridInput in;
    in.gyro = Eigen::Vector3d(0.3, 0.0, 0.1);  // a gyro that disagrees with the accelerometer
    in.qri = true;
    for (int k = 0; k < 200; ++k) {
      in.stamp = k * 0.005;
      in.accel = level;
      est.step(in);
    }
    // 3 s without samples; afterwards the body is tilted by 0.4 rad about x.
    const Eigen::Vector3d tilted =
        9.80665 * rotation::gravity_direction<double>(Eigen::Vector3d(0.4, 0.0, 0.0));
    in.stamp = 0.995 + 3.0;
    in.accel = tilted;
    in.qri = mode == HybridMode::kStandard;  // hybrid: not quasi-static yet
    const HybridOutput& gap = est.step(in);
    EXPECT_EQ(gap.clock, SampleClock::Step::kLongGap);
    EXPECT_EQ(gap.dt, 0.0) << "a long gap is not integrated";
    if (mode == HybridMode::kHybrid) {
      EXPECT_EQ(est.reacquisitions(), 0);
      in.stamp += 0.005;
      in.qri = true;  // the first quasi-static sample re-acquires
      est.step(in);
    }
    EXPECT_EQ(est.reacquisitions(), 1);
    EXPECT_NEAR(est.angle_filter().euler()(0), 0.4, 1e-9);
    EXPECT_NEAR(est.angle_filter().euler()(1), 0.0, 1e-9);
    EXPECT_TRUE(est.output().p_theta.isApprox(c.angle.p0 * Eigen::Matrix2d::Identity(), 1e-12));
    EXPECT_EQ(est.clock().long_gaps(), 1);
  }
}

TEST(HybridTime, InitialisationFromRestCountsSeconds) {
  // 1 s of rest at 100 Hz and at 400 Hz: 100 and 400 samples; with 30 % dropped, the sample that
  // completes the second (to half a sample).
  for (double rate : {100.0, 400.0}) {
    for (bool drop : {false, true}) {
      HybridConfig c;
      c.init_rest_s = 1.0;
      HybridOrientationEstimator est(c);
      std::mt19937_64 rng(1);
      std::bernoulli_distribution keep(0.7);
      double done_at = kNan;
      for (int k = 0; k < static_cast<int>(2 * rate); ++k) {
        if (drop && k > 3 && !keep(rng)) continue;
        HybridInput in;
        in.stamp = 10.0 + k / rate;
        in.gyro = Eigen::Vector3d(0.01, 0, 0);
        in.accel = Eigen::Vector3d(0, 0, 9.81);
        if (!est.step(in).initializing && std::isnan(done_at)) done_at = in.stamp - 10.0;
      }
      // Done at the first sample whose span (from the first rest sample) plus one sample covers
      // 1 s − half a sample: t = 1 − 1.5/rate (exactly that sample when none is dropped).
      if (!drop) {
        EXPECT_NEAR(done_at, (rate - 1) / rate, 1e-9) << rate;
      } else {
        EXPECT_GE(done_at, 1.0 - 1.5 / rate - 1e-9) << rate;
        EXPECT_LT(done_at, 1.0 + 0.05) << rate;
      }
    }
  }
}

TEST(GravityMonitorTime, DurationsAreSecondsAtAnyRate) {
  // QRI after debounce_s of raw accepts; the lock-out and re-acquisition after lockout_s and
  // reacquire_s without an accept; at 100 and 400 Hz the same times (to one sample).
  for (double rate : {100.0, 400.0}) {
    GravityMonitorConfig c = GravityMonitorConfig::seed();
    c.debounce_s = 0.05;
    c.reacquire_s = 2.0;
    GravityMonitor f1(c);
    SampleClock clock;
    double qri_at = kNan, reacquired_at = kNan;
    const Eigen::Vector3d still = Eigen::Vector3d::Zero();
    for (int k = 0; k < static_cast<int>(5 * rate); ++k) {
      const double t = k / rate;
      clock.tick(t);
      // Accepts during the first second, then a far-off norm (rejected) for the rest.
      const Eigen::Vector3d a(0, 0, t < 1.0 ? 9.80665 : 20.0);
      const auto& o = f1.step(a, &still, clock.dt(), clock.median_dt());
      if (o.qri && std::isnan(qri_at)) qri_at = t;
      if (f1.reacquisitions() > 0 && std::isnan(reacquired_at)) reacquired_at = t;
    }
    // Debounce: QRI at the sample where the accepts cover 50 ms − half a sample; the first
    // sample has no dt, so that is sample round(0.05·rate) (t = 0.05 exactly).
    EXPECT_NEAR(qri_at, 0.05, 0.5 / rate + 1e-9) << rate;
    // Re-acquisition: the first sample more than 2 s + half a sample after the last accept
    // (t = 1 − 1/rate), i.e. at t ≈ 3 s.
    EXPECT_NEAR(reacquired_at, 3.0, 1.0 / rate + 1e-9) << rate;
  }
}

TEST(GravityMonitorTime, LongGapRestartsTheDebounce) {
  GravityMonitorConfig c = GravityMonitorConfig::seed();
  c.debounce_s = 0.05;
  GravityMonitor f1(c);
  SampleClock clock(0.5);
  const Eigen::Vector3d a(0, 0, 9.80665), still = Eigen::Vector3d::Zero();
  bool qri = false;
  for (int k = 0; k < 100; ++k) {
    clock.tick(k * 0.005);
    qri = f1.step(a, &still, clock.dt(), clock.median_dt()).qri;
  }
  EXPECT_TRUE(qri);
  // 2 s hole: the next samples must cover 50 ms again before QRI = 1.
  int first_qri = -1;
  for (int k = 0; k < 40; ++k) {
    const auto step = clock.tick(2.5 + k * 0.005);
    EXPECT_EQ(step == SampleClock::Step::kLongGap, k == 0);
    qri =
        f1.step(a, &still, clock.dt(), clock.median_dt(), step == SampleClock::Step::kLongGap).qri;
    if (qri && first_qri < 0) first_qri = k;
  }
  EXPECT_EQ(first_qri, 9);  // the 10th sample after the hole; the gap sample counts as one dt
}

// Graph runs: CSV logs with irregular stamps through the nodes.
class NodeTime : public ::testing::Test {
 protected:
  std::string write(const std::string& name, const std::vector<double>& t,
                    const std::vector<Eigen::Vector3d>& gyro,
                    const std::vector<Eigen::Vector3d>& accel) {
    std::string p = tmp_.path(name);
    std::ofstream f(p);
    f.precision(17);
    f << "t,gx,gy,gz,ax,ay,az\n";
    for (std::size_t k = 0; k < t.size(); ++k) {
      f << t[k];
      for (int i = 0; i < 3; ++i) f << ',' << gyro[k](i);
      for (int i = 0; i < 3; ++i) f << ',' << accel[k](i);
      f << '\n';
    }
    return p;
  }
  // Runs the graph of the csv_source `imu` reading `log` followed by `nodes_and_connections`
  // (YAML whose sink writes to OUT, replaced by `out`).
  RunSummary run_graph(const std::string& nodes_and_connections, const std::string& log,
                       const std::string& out) const {
    Graph g =
        test_support::build_graph("nodes:\n" + test_support::imu_csv_source_yaml(log) +
                                      test_support::replace_all(nodes_and_connections, "OUT", out),
                                  tmp_.root().string());
    return g.run();
  }
  test_support::TempDir tmp_{"fusegraph_time"};
};

TEST_F(NodeTime, AdaptiveWindowFitsTheTrueStampsAndSizesNFromTheMedian) {
  // A tilt ramp of 0.2 rad/s in roll: the window's slope is the ramp's (the fit is over the true
  // stamps). The cap is window_s: on a regular log exactly N = window_s / T samples; with drops
  // and jitter every window spans at most window_s (+ half a sample) and the longest reach it.
  enum Kind { kRegular, kDropped, kJittered };
  for (double rate : {100.0, 400.0}) {
    for (Kind kind : {kRegular, kDropped, kJittered}) {
      std::vector<double> t;
      if (kind == kRegular) {
        for (int k = 0; k < 6 * rate; ++k) t.push_back(3.0 + k / rate);
      } else {
        t = irregular_stamps(static_cast<int>(6 * rate), 1.0 / rate, 9);
        if (kind == kDropped) {  // the same drops on the regular grid
          for (double& s : t) s = std::round(s * rate) / rate;
          t.erase(std::unique(t.begin(), t.end()), t.end());
        }
      }
      std::vector<Eigen::Vector3d> gyro(t.size(), Eigen::Vector3d::Zero()), accel;
      for (double s : t) {
        accel.push_back(9.81 * rotation::gravity_direction<double>(Eigen::Vector3d(0.2 * s, 0, 0)));
      }
      const std::string log = write("ramp.csv", t, gyro, accel), out = tmp_.path("w.csv");
      const RunSummary summary = run_graph(
          "  window: {type: adaptive_window, params: {d: 1.0e-6, window_s: 0.5}}\n"
          "  out: {type: csv_sink, params: {path: OUT, inputs: [rate, window]}}\n"
          "connections:\n  - imu.accel -> window.accel\n"
          "  - window.rate -> out.rate\n  - window.window -> out.window\n",
          log, out);
      EXPECT_EQ(test_support::report_count(summary, "window", "long stamp gaps"), 0);
      if (kind != kRegular) {
        EXPECT_GT(test_support::report_count(summary, "window", "stamp gaps"), 0.1 * rate);
      }
      CsvReader r(out);
      const int rate_col = r.column("rate.0"), window_col = r.column("window");
      int max_window = 0, checked = 0;
      double max_span = 0.0;
      for (std::size_t k = 0; r.next(); ++k) {
        const int n = static_cast<int>(r.value(window_col));
        if (n >= 2) {
          ASSERT_NEAR(r.value(rate_col), 0.2, 1e-6) << rate;
          ++checked;
        }
        max_window = std::max(max_window, n);
        max_span = std::max(max_span, t[k] - t[k - n]);
      }
      EXPECT_GT(checked, static_cast<int>(4 * rate));
      // Half a median dt of slack; the running median of jittered stamps is within 20 % of T.
      EXPECT_LE(max_span, 0.5 + (kind == kJittered ? 0.6 : 0.5) / rate + 1e-9) << rate << kind;
      EXPECT_GE(max_span, 0.5 - 3.0 / rate) << rate << " " << kind;
      if (kind == kRegular) {
        EXPECT_EQ(max_window, static_cast<int>(std::round(0.5 * rate)));
      }
    }
  }
}

TEST_F(NodeTime, NoRateInAnyConfigTheSameLogAtTwoRatesGivesTheSameAttitude) {
  // hybrid_filter (standard mode) on a constant rotation sampled at 100 Hz and at 333 Hz with
  // drops: the last attitude is the closed form of the elapsed time in both (accelerometer cells
  // NaN: predict only).
  const Eigen::Vector3d omega(0.4, -0.2, 0.9);
  for (double rate : {100.0, 333.0}) {
    const std::vector<double> t = irregular_stamps(static_cast<int>(4 * rate), 1.0 / rate, 2);
    std::vector<Eigen::Vector3d> gyro(t.size(), omega),
        accel(t.size(), Eigen::Vector3d(0, 0, kNan));
    accel[0] = Eigen::Vector3d(0, 0, 9.81);  // sets nothing: standard mode starts level anyway
    const std::string log = write("rot.csv", t, gyro, accel), out = tmp_.path("q.csv");
    run_graph(
        "  kf: {type: hybrid_filter, params: {mode: standard}}\n"
        "  out: {type: csv_sink, params: {path: OUT, inputs: [quaternion]}}\n"
        "connections:\n  - imu.gyro -> kf.gyro\n  - imu.accel -> kf.accel\n"
        "  - kf.quaternion -> out.quaternion\n",
        log, out);
    CsvReader r(out);
    Eigen::Vector4d q = Eigen::Vector4d::Zero();
    const std::vector<int> cols{r.column("quaternion.w"), r.column("quaternion.x"),
                                r.column("quaternion.y"), r.column("quaternion.z")};
    while (r.next()) {
      for (int i = 0; i < 4; ++i) q(i) = r.value(cols[i]);
    }
    // The first sample updated the tilt from the level accelerometer (zero innovation) and had no
    // dt; every later one integrates: q = exp(ω (t_last − t_0)).
    const Eigen::Quaterniond truth = rotation::quaternion_exp<double>(omega * (t.back() - t[0]));
    EXPECT_LT(Eigen::Quaterniond(q(0), q(1), q(2), q(3)).angularDistance(truth), 1e-9) << rate;
  }
}

}  // namespace
}  // namespace fusegraph::hybrid
