// Bad input on the simulated walk (3 s of rest, then walking, 100 Hz): NaN bursts, a saturated
// accelerometer during heel strikes, a gyro spike of 1e154 rad/s, and stamps that repeat or jump
// back. Each case runs twice:
//   - into AttitudeFilter directly, every raw value passed on (the filter's own guards), with the
//     full 7×7 covariance checked at every sample: finite, symmetric, positive semi-definite;
//   - through attitude_filter in a graph (csv_source → node → csv_sink, or a replay source that
//     delivers the bad stamps to the node itself): one row per input row, every cell of every
//     row after the first estimate finite, the tilt covariance output PSD.
// And in both, the inclination error is back under 1° within 5 s of the event.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "attitude_filter.hpp"
#include "attitude_graph.hpp"
#include "attitude_sim.hpp"
#include "fusegraph/plugin.hpp"

namespace fusegraph::attitude_test {

// A source that replays a table of rows with whatever stamps they carry (csv_source itself skips
// rows whose time does not increase, so it cannot deliver such stamps to the node).
struct ReplayRow {
  double t;
  Eigen::Vector3d gyro, accel;
};
std::vector<ReplayRow>& replay_table() {
  static std::vector<ReplayRow> rows;
  return rows;
}

class ReplaySource final : public Source {
 public:
  void configure(const Params&, Ports& ports) override {
    ports.output("gyro", types::kVector3, gyro_, "rad/s");
    ports.output("accel", types::kVector3, accel_, "m/s²");
  }
  void start() override { k_ = 0; }
  void reset() override { k_ = 0; }
  bool advance(double* time) override {
    const auto& rows = replay_table();
    if (k_ >= rows.size()) return false;
    const ReplayRow& r = rows[k_++];
    *time = r.t;
    if (r.gyro.allFinite()) {
      gyro_.set(r.gyro, r.t);
    } else {
      gyro_.invalidate(r.t);
    }
    if (r.accel.allFinite()) {
      accel_.set(r.accel, r.t);
    } else {
      accel_.invalidate(r.t);
    }
    return true;
  }
  void step(const Tick&) override {}

 private:
  std::size_t k_ = 0;
  OutputPort<3> gyro_, accel_;
};

}  // namespace fusegraph::attitude_test

FUSEGRAPH_REGISTER_NODE(fusegraph::attitude_test::ReplaySource, "attitude_test_replay",
                        "test source: rows with arbitrary stamps");

namespace fusegraph::attitude_test {
namespace {

using attitude::AttitudeFilter;
using attitude::AttitudeFilterParams;
using attitude::SampleUse;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<ImuSample> walk(double duration, bool heel_strike, std::uint64_t seed = 5) {
  const Motion motion(walk_config(duration, heel_strike), seed, 3.0);
  ImuOptions o;
  o.duration = duration;
  o.bias = Eigen::Vector3d(0.004, -0.006, 0.003);
  o.seed = seed;
  return simulate(motion, o);
}

struct DirectRun {
  ErrorTrace error;                   // against the truth, at the real time of each sample
  std::vector<Eigen::Quaterniond> q;  // the estimate at each of those samples
  double worst_asymmetry = 0.0;       // max |P − Pᵀ| / max |P|
  double worst_eigenvalue = 0.0;      // min over samples of λ_min(P) / max |P|
  bool all_finite = true;
  int rejected = 0, propagated = 0, recoveries = 0;
};

// Every raw value goes to the filter (no NaN screening as the node does): dt from the stamps
// as the node takes it (the time of a rejected sample carried to the next one; a run of rows
// skipped for their stamps spanning more than max_gap makes the next dt a long gap).
DirectRun run_direct(const std::vector<ImuSample>& data, const std::vector<double>& stamps = {},
                     const AttitudeFilterParams& p = {}) {
  AttitudeFilter f(p);
  SampleClock clock(p.max_gap);
  double pending = 0.0;
  int skipped_run = 0;
  DirectRun r;
  for (std::size_t k = 0; k < data.size(); ++k) {
    const ImuSample& s = data[k];
    const double t = stamps.empty() ? s.t : stamps[k];
    if (SampleClock::accepted(clock.tick(t))) {
      double dt = clock.dt() + pending;
      if (skipped_run * clock.median_dt() > p.max_gap) dt = std::max(dt, 2.0 * p.max_gap);
      skipped_run = 0;
      const SampleUse use =
          f.update(s.gyro, s.has_accel ? &s.accel : nullptr, dt, false, clock.median_dt());
      pending = use == SampleUse::kRejected && f.initialized() ? dt : 0.0;
      r.rejected += use == SampleUse::kRejected;
      r.propagated += use == SampleUse::kPropagated;
    } else {
      ++skipped_run;
    }
    if (!f.initialized()) continue;
    const auto& pm = f.covariance();
    r.all_finite = r.all_finite && f.orientation().coeffs().allFinite() && pm.allFinite() &&
                   f.gyro_bias().allFinite() && std::abs(f.orientation().norm() - 1.0) < 1e-12;
    const double scale = pm.cwiseAbs().maxCoeff();
    r.worst_asymmetry =
        std::max(r.worst_asymmetry, (pm - pm.transpose()).cwiseAbs().maxCoeff() / scale);
    const double lmin = Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 7, 7>>(
                            0.5 * (pm + pm.transpose()), Eigen::EigenvaluesOnly)
                            .eigenvalues()
                            .minCoeff();
    r.worst_eigenvalue = std::min(r.worst_eigenvalue, lmin / scale);
    r.error.t.push_back(s.t);  // the real time (the truth's), whatever the stamp said
    r.error.error.push_back(inclination_error(f.orientation(), s.truth));
    r.q.push_back(f.orientation());
  }
  r.recoveries = static_cast<int>(f.recoveries());
  return r;
}

void expect_healthy(const DirectRun& r) {
  ASSERT_FALSE(r.error.t.empty());
  EXPECT_TRUE(r.all_finite);
  // One copy of each block, the diagonal blocks symmetrised after every operation: the full
  // matrix is symmetric exactly (the earlier dense P was off by ~1e-16 after propagation-only
  // steps).
  EXPECT_EQ(r.worst_asymmetry, 0.0);
  EXPECT_GT(r.worst_eigenvalue, -1e-12);  // PSD to rounding
  EXPECT_EQ(r.recoveries, 0);             // bad input is rejected before it reaches the state
}

struct GraphRun {
  ErrorTrace error;
  std::vector<Eigen::Quaterniond> q;
  std::size_t rows = 0;
  bool all_finite = true;
  double worst_tilt_eigenvalue = 0.0;  // min λ of the 2×2 tilt covariance output / its max
  RunSummary summary;
};

// The node through a graph. `truth_rows[i]` is the sample behind output row i.
GraphRun run_graph(const test_support::TempDir& dir, const std::string& source_yaml,
                   const std::string& log, const std::vector<ImuSample>& truth_rows,
                   const std::string& params = "") {
  GraphRun g;
  const CsvTable out = run_pipeline(
      dir, pipeline_yaml(source_yaml, "attitude_filter", params, {"quaternion", "tilt_covariance"}),
      log, &g.summary);
  g.rows = out.rows.size();
  const int cq = out.column("quaternion"), cc = out.column("tilt_covariance");
  EXPECT_GE(cq, 0);
  EXPECT_GE(cc, 0);
  if (cq < 0 || cc < 0 || out.rows.size() != truth_rows.size()) return g;
  bool started = false;
  for (std::size_t i = 0; i < out.rows.size(); ++i) {
    const auto& row = out.rows[i];
    if (!started && std::isnan(row[cq])) continue;  // before the first estimate: empty cells
    started = true;
    for (const double v : row) g.all_finite = g.all_finite && std::isfinite(v);
    Eigen::Matrix2d c;
    c << row[cc], row[cc + 1], row[cc + 2], row[cc + 3];
    // symmetric to rounding (a propagation-only step does not re-symmetrise P)
    g.all_finite = g.all_finite && std::abs(c(0, 1) - c(1, 0)) <= 1e-12 * c.cwiseAbs().maxCoeff();
    const Eigen::Vector2d l = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(c).eigenvalues();
    g.worst_tilt_eigenvalue =
        std::min(g.worst_tilt_eigenvalue, l.minCoeff() / l.cwiseAbs().maxCoeff());
    g.error.t.push_back(truth_rows[i].t);
    g.error.error.push_back(inclination_error(row_quaternion(row, cq), truth_rows[i].truth));
    g.q.push_back(row_quaternion(row, cq));
  }
  return g;
}

// What the bad input did: the inclination between the estimate and that of the same filter on
// the clean log, at the same sample (the walk's own error, which peaks at about 1.5° here with
// or without bad input, does not enter).
ErrorTrace deviation(const ErrorTrace& e, const std::vector<Eigen::Quaterniond>& q,
                     const DirectRun& clean) {
  ErrorTrace d;
  for (std::size_t i = 0; i < e.t.size(); ++i) {
    const auto it = std::lower_bound(clean.error.t.begin(), clean.error.t.end(), e.t[i]);
    if (it == clean.error.t.end() || *it != e.t[i]) continue;
    d.t.push_back(e.t[i]);
    d.error.push_back(
        inclination_error(q[i], clean.q[static_cast<std::size_t>(it - clean.error.t.begin())]));
  }
  return d;
}

// The time from the end of an event until the inclination error is under 1° for good (within
// the following `horizon` seconds), s.
double recovery_time(const ErrorTrace& e, double event_end, double horizon = 20.0) {
  double last = 0.0;
  for (std::size_t k = 0; k < e.t.size(); ++k) {
    if (e.t[k] >= event_end && e.t[k] < event_end + horizon && e.error[k] >= 1.0 * kDeg) {
      last = e.t[k] - event_end;
    }
  }
  return last;
}

// Prints the event's effect and returns its recovery time: under 1° of deviation from the
// clean run for good after `recovery_time` s.
double report(const char* name, const ErrorTrace& dev, const ErrorTrace& truth, double event,
              double event_end) {
  const double rec = recovery_time(dev, event_end);
  std::printf(
      "%s: deviation from the clean run max %.3f°, under 1° %.2f s after the end; "
      "error vs truth max %.3f° before (10 s), %.3f° after (2 s), %.3f° from 5 s after\n",
      name, dev.max(event, event_end + 20.0) / kDeg, rec, truth.max(event - 10.0, event) / kDeg,
      truth.max(event, event_end + 2.0) / kDeg,
      truth.max(event_end + 5.0, event_end + 12.0) / kDeg);
  return rec;
}

// The bound of the issue: back under 1° within 5 s of the end of the event.
constexpr double kRecovery = 5.0;

class AttitudeRobustness : public ::testing::Test {
 protected:
  test_support::TempDir tmp_{"fusegraph_attitude_robust"};
};

// 0.5 s with gyro and accel NaN at 15 s; 0.5 s with only the accelerometer NaN at 45 s.
struct NanCase {
  std::vector<ImuSample> clean, data;
  int both = 0, accel_only = 0;
};
NanCase nan_bursts() {
  NanCase c;
  c.clean = c.data = walk(70.0, false);
  for (ImuSample& s : c.data) {
    if (s.t >= 15.0 && s.t < 15.5) {
      s.gyro = s.accel = Eigen::Vector3d::Constant(kNaN);
      ++c.both;
    }
    if (s.t >= 45.0 && s.t < 45.5) {
      s.accel = Eigen::Vector3d(kNaN, 0.0, kNaN);
      ++c.accel_only;
    }
  }
  return c;
}

TEST_F(AttitudeRobustness, NanBursts) {
  const NanCase c = nan_bursts();
  ASSERT_GE(c.both, 49);
  const DirectRun clean = run_direct(c.clean);
  const DirectRun d = run_direct(c.data);
  const ErrorTrace dev = deviation(d.error, d.q, clean);
  const double rec_both = report("NaN gyro+accel 0.5 s, direct", dev, d.error, 15.0, 15.5);
  const double rec_accel = report("NaN accel 0.5 s, direct", dev, d.error, 45.0, 45.5);
  expect_healthy(d);
  EXPECT_EQ(d.rejected, c.both);          // the gyro NaN samples
  EXPECT_EQ(d.propagated, c.accel_only);  // the accel NaN samples: the gyro alone
  EXPECT_LT(rec_accel, kRecovery);
  // Without the gyro for 0.5 s (above max_gap_s 0.25) the tilt is re-acquired: the mean force
  // in the gyro frame over acquire_s, then the filter from its steady state with the velocity
  // unknown. (With max_gap_s 1 the hole was bridged by interpolation, which missed up to 9° of
  // tilt mid-walk and took 10-15 s to get back under 1°.)
  EXPECT_LT(rec_both, kRecovery);

  const GraphRun g = run_graph(tmp_, csv_source_yaml(), write_log(tmp_, c.data), c.data);
  const ErrorTrace gdev = deviation(g.error, g.q, clean);
  const double grec_both = report("NaN gyro+accel 0.5 s, graph", gdev, g.error, 15.0, 15.5);
  EXPECT_EQ(g.rows, c.data.size());
  EXPECT_TRUE(g.all_finite);
  EXPECT_GT(g.worst_tilt_eigenvalue, -1e-12);
  EXPECT_EQ(test_support::report_count(g.summary, "att", "gyro missing or non-finite"), c.both);
  // (a row without gyro is skipped before its accelerometer is looked at)
  EXPECT_EQ(test_support::report_count(g.summary, "att", "accel missing or non-finite"),
            c.accel_only);
  EXPECT_EQ(test_support::report_count(g.summary, "att", "tilt (re-)acquisitions"), 2);
  EXPECT_EQ(test_support::report_count(g.summary, "att", "long stamp gaps"), 1);
  EXPECT_LT(recovery_time(gdev, 45.5), kRecovery);
  EXPECT_LT(grec_both, kRecovery);
}

TEST_F(AttitudeRobustness, SaturatedAccelerometerDuringHeelStrikes) {
  const std::vector<ImuSample> data = walk(40.0, true);
  const double range = 2.0 * 9.81;
  int clipped = 0;
  std::vector<ImuSample> saturated = data;
  for (ImuSample& s : saturated) {
    const Eigen::Vector3d a = s.accel.cwiseMax(-range).cwiseMin(range);
    clipped += a != s.accel;
    s.accel = a;
  }
  const DirectRun clean = run_direct(data);
  const DirectRun d = run_direct(saturated);
  const ErrorTrace dev = deviation(d.error, d.q, clean);
  std::printf(
      "%d samples clipped at ±2 g; inclination RMSE from 10 s: %.3f° unclipped, %.3f° "
      "clipped; max deviation between the two %.3f°\n",
      clipped, clean.error.rms(10.0) / kDeg, d.error.rms(10.0) / kDeg, dev.max(0.0) / kDeg);
  EXPECT_GT(clipped, 20);  // the strongest strikes (10-30 m/s² pulses of 20 ms)
  expect_healthy(d);
  // Strikes all through the walk: the clipped run must stay within 1° of the unclipped one
  // (measured 0.1°: the clipped impulse is short and mostly vertical, so it hardly moves the
  // horizontal pseudo-velocity), and its RMSE within 10 % of it.
  EXPECT_LT(dev.max(0.0), 1.0 * kDeg);
  EXPECT_LT(d.error.rms(10.0), 1.1 * clean.error.rms(10.0));

  // accel_max just below the sensor's range: the samples at the rail are not corrected with
  // (propagated only). (A reading *equal* to accel_max counts as in range: "a larger |a_i|".)
  AttitudeFilterParams ranged;
  ranged.accel_max = 0.999 * range;
  const DirectRun r = run_direct(saturated, {}, ranged);
  const ErrorTrace rdev = deviation(r.error, r.q, clean);
  std::printf(
      "accel_max = 0.999 · 2 g: %d samples propagated only; RMSE %.3f°, max deviation "
      "%.3f°\n",
      r.propagated, r.error.rms(10.0) / kDeg, rdev.max(0.0) / kDeg);
  expect_healthy(r);
  EXPECT_EQ(r.propagated, clipped);
  EXPECT_LT(rdev.max(0.0), 1.0 * kDeg);

  const GraphRun g = run_graph(tmp_, csv_source_yaml(), write_log(tmp_, saturated), saturated);
  EXPECT_EQ(g.rows, saturated.size());
  EXPECT_TRUE(g.all_finite);
  EXPECT_GT(g.worst_tilt_eigenvalue, -1e-12);
  EXPECT_LT(deviation(g.error, g.q, clean).max(0.0), 1.0 * kDeg);
}

TEST_F(AttitudeRobustness, GyroSpike) {
  const std::vector<ImuSample> clean_data = walk(40.0, false);
  std::vector<ImuSample> data = clean_data;
  // One sample of 1e154 rad/s on every axis at 15 s (its square is still finite, a sum of three
  // is not far from overflow), and a single-axis one at 25 s.
  std::size_t k15 = 0, k25 = 0;
  for (std::size_t k = 0; k < data.size(); ++k) {
    if (k15 == 0 && data[k].t >= 15.0) k15 = k;
    if (k25 == 0 && data[k].t >= 25.0) k25 = k;
  }
  data[k15].gyro = Eigen::Vector3d::Constant(1e154);
  data[k25].gyro = Eigen::Vector3d(0.0, -1e154, 0.0);
  const DirectRun clean = run_direct(clean_data);
  const DirectRun d = run_direct(data);
  const ErrorTrace dev = deviation(d.error, d.q, clean);
  const double rec = report("gyro spike, direct", dev, d.error, 15.0, 15.01);
  expect_healthy(d);
  EXPECT_EQ(d.rejected, 2);
  EXPECT_LT(rec, kRecovery);
  // One sample bridged by interpolation: the only visible effect is the estimate the node holds
  // at the rejected sample, one sample of rotation behind (≤ 0.4 rad/s × 10 ms = 0.23°;
  // measured 0.19°).
  EXPECT_LT(dev.max(0.0), 0.3 * kDeg);

  const GraphRun g = run_graph(tmp_, csv_source_yaml(), write_log(tmp_, data), data);
  EXPECT_EQ(g.rows, data.size());
  EXPECT_TRUE(g.all_finite);
  EXPECT_GT(g.worst_tilt_eigenvalue, -1e-12);
  EXPECT_EQ(test_support::report_count(g.summary, "att", "rejected"), 2);
  EXPECT_LT(deviation(g.error, g.q, clean).max(0.0), 0.3 * kDeg);
}

// Stamps: a repeated stamp at 12 s (the sample carries its predecessor's stamp), a single
// backward glitch at 25 s (one sample stamped 0.3 s early), and at 38 s the clock set back by
// 0.5 s for the rest of the log (every sample until the stamps pass the last accepted one is
// backward, ≈ 0.5 s of data, then the stamps run on with a constant offset).
struct StampCase {
  std::vector<double> stamps;
  int repeated = 0, backward = 0;
};

StampCase bad_stamps(const std::vector<ImuSample>& data) {
  StampCase c;
  double last = -1.0;
  bool repeated_done = false, glitch_done = false;
  for (std::size_t k = 0; k < data.size(); ++k) {
    double t = data[k].t;
    if (t >= 38.0) t -= 0.5;
    if (!repeated_done && data[k].t >= 12.0) {
      t = c.stamps.back();
      repeated_done = true;
    } else if (!glitch_done && data[k].t >= 25.0) {
      t -= 0.3;
      glitch_done = true;
    }
    c.stamps.push_back(t);
    // What a SampleClock makes of it (the reference for the node's counters).
    if (t == last) {
      ++c.repeated;
    } else if (t < last) {
      ++c.backward;
    } else {
      last = t;
    }
  }
  return c;
}

// The recovery bounds of the stamp cases, for every way of running them.
void expect_stamp_recovery(const ErrorTrace& dev, const ErrorTrace& truth, const char* how,
                           double jump_bound = kRecovery) {
  auto near = [](const ErrorTrace& e, double from, double to) {
    ErrorTrace w;
    for (std::size_t k = 0; k < e.t.size(); ++k) {
      if (e.t[k] >= from && e.t[k] < to) {
        w.t.push_back(e.t[k]);
        w.error.push_back(e.error[k]);
      }
    }
    return w;
  };
  // (each event judged before the next one: the repeat in [12, 25), the glitch in [25, 38))
  const ErrorTrace dev_repeat = near(dev, 0.0, 25.0), dev_glitch = near(dev, 0.0, 38.0);
  const double rec_repeat =
      report((std::string(how) + ", repeated stamp").c_str(), dev_repeat, truth, 12.0, 12.01);
  const double rec_glitch =
      report((std::string(how) + ", backward glitch").c_str(), dev_glitch, truth, 25.0, 25.01);
  const double rec_jump =
      report((std::string(how) + ", clock set back").c_str(), dev, truth, 38.0, 38.5);
  EXPECT_LT(rec_repeat, kRecovery);
  EXPECT_LT(rec_glitch, kRecovery);
  // The clock set back: the ≈ 0.5 s of samples behind the stamps are skipped and their rotation
  // is lost, while the next accepted stamp comes a regular dt after the last one. The node
  // counts the skipped run: longer than max_gap_s, it re-acquires as after a gap.
  EXPECT_LT(rec_jump, jump_bound);
}

TEST_F(AttitudeRobustness, RepeatedAndBackwardStampsThroughTheNode) {
  const std::vector<ImuSample> data = walk(60.0, false);
  const StampCase c = bad_stamps(data);
  std::printf("stamps: %d repeated, %d backward\n", c.repeated, c.backward);
  ASSERT_EQ(c.repeated, 1);
  ASSERT_GT(c.backward, 45);  // the glitch and ≈ 0.5 s after the jump

  const DirectRun clean = run_direct(data);
  const DirectRun d = run_direct(data, c.stamps);
  expect_healthy(d);
  expect_stamp_recovery(deviation(d.error, d.q, clean), d.error, "direct");

  // The node sees every bad stamp (replay source), skips and counts it, holds its estimate.
  auto& table = replay_table();
  table.clear();
  for (std::size_t k = 0; k < data.size(); ++k) {
    table.push_back({c.stamps[k], data[k].gyro, data[k].accel});
  }
  const GraphRun g = run_graph(tmp_, "  imu: {type: attitude_test_replay}\n", "", data);
  EXPECT_EQ(g.rows, data.size());
  EXPECT_TRUE(g.all_finite);
  EXPECT_GT(g.worst_tilt_eigenvalue, -1e-12);
  EXPECT_EQ(test_support::report_count(g.summary, "att", "stamps repeated"), c.repeated);
  EXPECT_EQ(test_support::report_count(g.summary, "att", "stamps backward"), c.backward);
  expect_stamp_recovery(deviation(g.error, g.q, clean), g.error, "node");
  // The node's output equals the filter run directly on the same stamps (the replay delivers no
  // NaN, so the node's screening changes nothing).
  ASSERT_EQ(g.error.t.size(), d.error.t.size());
  for (std::size_t i = 0; i < g.error.t.size(); ++i) {
    ASSERT_NEAR(g.error.error[i], d.error.error[i], 1e-12) << "t=" << g.error.t[i];
  }
}

TEST_F(AttitudeRobustness, RepeatedAndBackwardStampsThroughCsvSource) {
  // The same stamps in a CSV file: csv_source itself skips (and counts) the rows whose time
  // does not increase, so the node sees only increasing stamps (the glitch and the repeat as a
  // 2-sample gap); the sink writes one row per delivered row.
  const std::vector<ImuSample> data = walk(60.0, false);
  const StampCase c = bad_stamps(data);
  std::vector<ImuSample> delivered;
  double last = -1.0;
  for (std::size_t k = 0; k < data.size(); ++k) {
    if (c.stamps[k] > last) {
      delivered.push_back(data[k]);
      last = c.stamps[k];
    }
  }
  const DirectRun clean = run_direct(data);
  const GraphRun g = run_graph(tmp_, csv_source_yaml(), write_log(tmp_, data, c.stamps), delivered);
  EXPECT_EQ(g.rows, delivered.size());
  EXPECT_EQ(test_support::report_count(g.summary, "imu", "rows skipped: time not increasing"),
            c.repeated + c.backward);
  EXPECT_TRUE(g.all_finite);
  EXPECT_GT(g.worst_tilt_eigenvalue, -1e-12);
  expect_stamp_recovery(deviation(g.error, g.q, clean), g.error, "csv_source");
}

}  // namespace
}  // namespace fusegraph::attitude_test
