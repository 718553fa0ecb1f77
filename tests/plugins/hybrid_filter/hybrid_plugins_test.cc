// The hybrid-filter plugins through a Graph built from YAML (plugins linked statically):
// gravity_monitor + adaptive_window + hybrid_filter reproduce the estimator classes composed by
// hand (imu_model: hybrid_imu_model_test.cc); configuration errors; NaN cells; configs/hybrid.yaml
// and configs/standard_kf.yaml run.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "fusegraph/graph.hpp"
#include "fusegraph/io/csv.hpp"
#include "fusegraph/math/foaw.hpp"
#include "fusegraph/math/foaw_stamped.hpp"
#include "fusegraph/math/rotation.hpp"
#include "fusegraph/math/sample_clock.hpp"
#include "fusegraph_test_support.hpp"
#include "gravity_monitor.hpp"
#include "hybrid_gait_input.hpp"
#include "hybrid_orientation_estimator.hpp"
#include "hybrid_plugins_fixture.hpp"
#include "hybrid_sim.hpp"

namespace fs = std::filesystem;

namespace fusegraph {
namespace {

using test_support::static_graph_options;

// The seed's pipeline (gravity_monitor → adaptive_window → hybrid_filter) after the source, with a
// sink (path OUT) of everything HandComposedPipeline is compared on.
std::string seed_pipeline_yaml() {
  test_support::HybridPipelineYaml pipeline;
  pipeline.monitor_params = "sigma_accel: 0.0147, vector_test: false, rest_s: 0";
  pipeline.window_params = "d: 0.0075, window_s: 0.5";
  pipeline.hybrid_params = "sigma_accel: 0.0147, sigma_gyro: 0.00175, q_d: 1.0e-6";
  return pipeline.nodes() +
         "  out: {type: csv_sink, params: {path: OUT, inputs: [euler, quaternion, drift, qri, "
         "gamma_d, window, nis]}}\n"
         "connections:\n" +
         pipeline.connections() +
         test_support::connection_lines(
             {"hybrid.euler -> out.euler", "hybrid.quaternion -> out.quaternion",
              "hybrid.drift -> out.drift", "monitor.qri -> out.qri",
              "hybrid.gamma_d -> out.gamma_d", "hybrid.window_used -> out.window",
              "hybrid.nis -> out.nis"});
}

// The same composition by hand: F1 → FOAW on the tilt → estimator with the window given, the
// time of all three from the stamps (one clock: every node sees the same stamps here).
class HandComposedPipeline {
 public:
  HandComposedPipeline() : f1_(monitor_config()), est_(estimator_config()) {
    fo_.band = Eigen::Vector2d::Constant(0.0075);
  }

  // One sample through the three; F1's QRI in *qri.
  const hybrid::HybridOutput& step(const test::GaitSample& d, bool* qri) {
    clock_.tick(d.t);
    const auto& m = f1_.step(d.accel, &d.gyro, clock_.dt(), clock_.median_dt());
    const Eigen::Vector2d tilt = rotation::tilt_from_specific_force<double>(d.accel);
    if (!m.qri) {
      ring_.clear();
      stamps_.clear();
    } else {
      ring_.push(tilt);  // roll stays far from ±π here: no unwrapping needed
      stamps_.push(d.t, uniform_spacing(clock_.dt(), clock_.median_dt()));
    }
    fo_.max_window = clock_.samples_for(0.5);  // N = 100 at 200 Hz
    fo_.period = clock_.median_dt();
    const auto w = foaw_estimate(ring_, stamps_, fo_);
    hybrid::HybridInput in = hybrid::gait_input(d, m.qri);
    in.gamma_f = m.gamma_f;
    in.window_given = true;
    in.window = w.window;
    in.rate = w.slope;
    in.gamma_aew = w.window >= clock_.samples_for(0.125) && w.slope.cwiseAbs().maxCoeff() <= 1.0;
    *qri = m.qri;
    return est_.step(in);
  }

 private:
  static hybrid::GravityMonitorConfig monitor_config() {
    hybrid::GravityMonitorConfig mc = hybrid::GravityMonitorConfig::seed();
    mc.debounce_s = 0.05;
    mc.gyro_gate = 1.5;
    return mc;
  }
  static hybrid::HybridConfig estimator_config() {
    hybrid::HybridConfig hc;
    hc.drift.q_d = 1e-6;
    return hc;
  }

  hybrid::GravityMonitor f1_;
  SampleClock clock_{0.5};
  FoawOptions<2> fo_;
  FoawRing<2> ring_{501};
  StampRing stamps_{501};
  hybrid::HybridOrientationEstimator est_;
};

// A row of the seed pipeline's sink against the hand composition's output at sample k.
void expect_row_matches(const std::vector<double>& row, const hybrid::HybridOutput& o, bool qri,
                        std::size_t k) {
  for (int i = 0; i < 3; ++i) ASSERT_NEAR(row[1 + i], o.euler(i), 1e-12) << "k=" << k;
  for (int i = 0; i < 4; ++i) ASSERT_NEAR(row[4 + i], o.quaternion(i), 1e-12);
  ASSERT_NEAR(row[8], o.drift(0), 1e-12);
  ASSERT_EQ(row[10], qri ? 1.0 : 0.0);
  ASSERT_EQ(row[11], o.gamma_d ? 1.0 : 0.0);
  ASSERT_EQ(row[12], o.window);
}

TEST_F(HybridPlugins, PipelineReproducesTheEstimatorClasses) {
  test::GaitScenario s;
  s.duration = 20.0;
  const auto data = test::generate_gait(s);
  const std::string log = write_log(data), out = path("out.csv");
  const RunSummary summary = run_graph(log, seed_pipeline_yaml(), out, "pipeline.yaml");
  ASSERT_EQ(summary.samples, static_cast<std::int64_t>(data.size()));
  std::vector<std::string> header;
  const auto rows = read(out, &header);
  ASSERT_EQ(rows.size(), data.size());
  ASSERT_EQ(header[1], "euler.roll");

  HandComposedPipeline by_hand;
  double sq = 0.0;
  int updates = 0, count = 0;
  for (std::size_t k = 0; k < data.size(); ++k) {
    bool qri = false;
    const auto& o = by_hand.step(data[k], &qri);
    ASSERT_NO_FATAL_FAILURE(expect_row_matches(rows[k], o, qri, k));
    updates += o.gamma_d;
    if (data[k].t > 5.0) {
      const Eigen::Quaterniond q(o.quaternion(0), o.quaternion(1), o.quaternion(2),
                                 o.quaternion(3));
      const double e = test::inclination_error_deg(q, data[k].q);
      sq += e * e;
      ++count;
    }
  }
  EXPECT_GT(updates, 100) << "F2 must update through the adaptive_window ports";
  EXPECT_LT(std::sqrt(sq / count), 1.0);
}

TEST_F(HybridPlugins, StandardModeAndNanCellsCounted) {
  test::GaitScenario s;
  s.duration = 5.0;
  const auto data = test::generate_gait(s);
  const std::string log = write_log(data, 50), out = path("std.csv");
  const RunSummary summary =
      run_graph(log,
                "  kf: {type: hybrid_filter, params: {mode: standard}}\n"
                "  out: {type: csv_sink, params: {path: OUT, inputs: [euler, gamma_theta, nis]}}\n"
                "connections:\n" +
                    test_support::connection_lines(
                        {"imu.gyro -> kf.gyro", "imu.accel -> kf.accel", "kf.euler -> out.euler",
                         "kf.gamma_theta -> out.gamma_theta", "kf.nis -> out.nis"}),
                out, "standard.yaml");
  EXPECT_EQ(
      test_support::report_count(summary, "kf", "accel missing, non-finite or beyond accel_max"),
      static_cast<std::int64_t>(data.size() / 50));
  std::vector<std::string> header;
  const auto rows = read(out, &header);
  hybrid::HybridConfig hc;
  hc.mode = hybrid::HybridMode::kStandard;
  hybrid::HybridOrientationEstimator est(hc);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    hybrid::HybridInput in = hybrid::gait_input(data[k]);
    if (k % 50 == 5) in.accel(1) = std::numeric_limits<double>::quiet_NaN();
    const auto& o = est.step(in);
    ASSERT_EQ(rows[k][4], k % 50 == 5 ? 0.0 : 1.0) << "γ_θ ≡ 1 except on missing samples";
    for (int i = 0; i < 3; ++i) {
      ASSERT_TRUE(std::isfinite(rows[k][1 + i]));
      ASSERT_NEAR(rows[k][1 + i], o.euler(i), 1e-12);
    }
  }
}

TEST_F(HybridPlugins, ConfigurationErrorsNameTheKey) {
  const std::string log = write_log(test::generate_gait({}), 0);
  auto build = [&](const std::string& params) {
    const std::string text =
        graph_text(log, "  kf: {type: hybrid_filter, params: {mode: standard, " + params +
                            "}}\nconnections:\n  - imu.gyro -> kf.gyro\n"
                            "  - imu.accel -> kf.accel\n");
    return Graph::from_yaml(text, "bad.yaml", tmp_.root().string(), static_graph_options());
  };
  auto expect_error = [&](const std::string& params, const std::string& key) {
    try {
      build(params);
      ADD_FAILURE() << "accepted: " << params;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bad.yaml:"), std::string::npos) << e.what();
    }
  };
  expect_error("accel_covariance: [[1, 2, 0], [2, 1, 0], [0, 0, 1]]",
               "accel_covariance");  // indefinite
  expect_error("gyro_covariance: [[1, 0.5, 0], [0, 1, 0], [0, 0, 1]]",
               "gyro_covariance");  // asymmetric
  expect_error("sigma_accel: -1", "sigma_accel");
  expect_error("propagation: rk4", "propagation");
  expect_error("sigma_acel: 0.1", "sigma_acel");
  EXPECT_NO_THROW(build("accel_covariance: [[4e-4, 1e-5, 0], [1e-5, 4e-4, 0], [0, 0, 4e-4]]"));
}

TEST_F(HybridPlugins, ShippedConfigsRun) {
  test::GaitScenario s;
  s.duration = 10.0;
  const std::string log = write_log(test::generate_gait(s));
  for (const char* config : {"hybrid.yaml", "standard_kf.yaml", "hybrid_robust.yaml"}) {
    const std::string file = std::string(FUSEGRAPH_SOURCE_DIR) + "/configs/" + config;
    ASSERT_TRUE(fs::exists(file)) << file;
    const std::string out = path(std::string("out_") + config + ".csv");
    Graph g = Graph::from_file(file, static_graph_options({"imu.path=" + log, "out.path=" + out}));
    const RunSummary summary = g.run();
    EXPECT_EQ(summary.samples, 2000) << config;
    std::vector<std::string> header;
    const auto rows = read(out, &header);
    ASSERT_EQ(rows.size(), 2000u);
    // NIS exists only where F3 updated (an empty cell otherwise); every other value is finite.
    const auto column = [&](const std::string& name) {
      return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) -
                                      header.begin());
    };
    const std::size_t nis = column("nis"), gate = column("gamma_theta");
    for (const auto& r : rows) {
      for (std::size_t i = 0; i < r.size(); ++i) {
        if (i == nis && gate < r.size()) {
          ASSERT_EQ(std::isfinite(r[i]), r[gate] == 1.0) << config;
        } else {
          ASSERT_TRUE(std::isfinite(r[i])) << config << " column " << header[i];
        }
      }
    }
  }
}

}  // namespace
}  // namespace fusegraph
