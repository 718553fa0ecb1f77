// The attitude_filter and attitude_smoother nodes:
//  - every parameter `fusegraph plugins TYPE` lists (describe mode) has the default of
//    AttitudeFilterParams{}, and nothing is listed that the struct does not hold;
//  - bad values are configuration errors that name the file, line and key;
//  - attitude_filter in a graph writes what AttitudeFilter computes, one row per input row;
//  - attitude_smoother in a graph (an offline node: two passes, the source replayed) writes one
//    row per input row, equal to AttitudeSmoother run directly on the rows it buffered.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "attitude_filter.hpp"
#include "attitude_graph.hpp"
#include "attitude_params.hpp"
#include "attitude_sim.hpp"
#include "attitude_smoother.hpp"
#include "fusegraph/math/rotation.hpp"
#include "fusegraph/registry.hpp"

namespace fusegraph::attitude_test {
namespace {

using attitude::AttitudeFilterParams;
using attitude::AttitudeSmoother;

// key → the AttitudeFilterParams{} value it must default to (bools as 0/1, lists flattened).
std::map<std::string, std::vector<double>> expected_defaults() {
  const AttitudeFilterParams c;
  return {
      {"tau_acc_s", {c.tau_acc}},
      {"gyro_noise_density", {c.gyro_noise}},
      {"bias_sigma_init", {c.bias_sigma_init}},
      {"bias_random_walk", {c.bias_random_walk}},
      {"bias_max", {c.bias_max}},
      {"estimate_bias", {c.estimate_bias ? 1.0 : 0.0}},
      {"initial_bias", {c.initial_bias.x(), c.initial_bias.y(), c.initial_bias.z()}},
      {"rest_velocity_noise", {c.rest_velocity_noise}},
      {"rest_bias_noise", {c.rest_bias_noise}},
      {"rest_updates", {c.rest_updates ? 1.0 : 0.0}},
      {"rest_gyro_threshold", {c.rest.gyro_threshold}},
      {"rest_accel_threshold", {c.rest.accel_threshold}},
      {"rest_min_s", {c.rest.min_duration}},
      {"rest_filter_s", {c.rest.filter_time}},
      {"acquire_s", {c.acquire}},
      {"velocity_sigma_acquired", {c.velocity_sigma_acquired}},
      {"tilt_sigma_max", {c.tilt_sigma_max}},
      {"quasi_static_accel", {c.quasi_static_accel}},
      {"quasi_static_gyro", {c.quasi_static_gyro}},
      {"quasi_static_min_s", {c.quasi_static_min}},
      {"max_gap_s", {c.max_gap}},
      {"correction_interval_s", {c.correction_interval}},
      {"accel_delay_s", {c.accel_delay}},
      {"gravity", {c.gravity}},
      {"accel_max", {c.accel_max}},
      {"gyro_max", {c.gyro_max}},
  };
}

// "3", "0.000174533", "true", "[0, 0, 0]" → numbers.
std::vector<double> parse_default(const std::string& text) {
  if (text == "true") return {1.0};
  if (text == "false") return {0.0};
  std::vector<double> v;
  const char* p = text.c_str();
  while (*p != '\0') {
    if (*p == '[' || *p == ']' || *p == ',' || *p == ' ') {
      ++p;
      continue;
    }
    char* end = nullptr;
    v.push_back(std::strtod(p, &end));
    if (end == p) return {};  // not a number
    p = end;
  }
  return v;
}

class AttitudeNodeParams : public ::testing::TestWithParam<const char*> {};

TEST_P(AttitudeNodeParams, EveryListedDefaultIsTheParamsStructDefault) {
  NodePtr node = test_support::static_registry().create(GetParam());
  Params params = Params::describe();
  Ports ports;
  node->configure(params, ports);
  const auto expected = expected_defaults();
  std::set<std::string> listed;
  for (const ParamDoc& d : params.docs()) {
    listed.insert(d.key);
    const auto it = expected.find(d.key);
    ASSERT_NE(it, expected.end()) << "listed but not in AttitudeFilterParams: " << d.key;
    EXPECT_FALSE(d.required) << d.key;
    const std::vector<double> value = parse_default(d.default_value);
    ASSERT_EQ(value.size(), it->second.size()) << d.key << " = " << d.default_value;
    for (std::size_t i = 0; i < value.size(); ++i) {
      // The listing prints 6 significant digits (%g): a relative difference ≤ 5e-6.
      EXPECT_NEAR(value[i], it->second[i], 5e-6 * std::abs(it->second[i]))
          << d.key << " = " << d.default_value;
    }
  }
  EXPECT_EQ(listed.size(), expected.size()) << "a parameter is not listed";
  EXPECT_EQ(listed.size(), 26u);
  // And the values the node configures from no parameters at all are the struct, exactly.
  const AttitudeFilterParams read = attitude::read_attitude_params(Params::describe());
  const AttitudeFilterParams c;
  EXPECT_EQ(read.tau_acc, c.tau_acc);
  EXPECT_EQ(read.gyro_noise, c.gyro_noise);
  EXPECT_EQ(read.bias_sigma_init, c.bias_sigma_init);
  EXPECT_EQ(read.bias_random_walk, c.bias_random_walk);
  EXPECT_EQ(read.bias_max, c.bias_max);
  EXPECT_EQ(read.estimate_bias, c.estimate_bias);
  EXPECT_EQ(read.initial_bias, c.initial_bias);
  EXPECT_EQ(read.rest_velocity_noise, c.rest_velocity_noise);
  EXPECT_EQ(read.rest_bias_noise, c.rest_bias_noise);
  EXPECT_EQ(read.rest_updates, c.rest_updates);
  EXPECT_EQ(read.rest.gyro_threshold, c.rest.gyro_threshold);
  EXPECT_EQ(read.rest.gyro_max, c.rest.gyro_max);  // set from rest_gyro_threshold
  EXPECT_EQ(read.rest.accel_threshold, c.rest.accel_threshold);
  EXPECT_EQ(read.rest.min_duration, c.rest.min_duration);
  EXPECT_EQ(read.rest.filter_time, c.rest.filter_time);
  EXPECT_EQ(read.acquire, c.acquire);
  EXPECT_EQ(read.velocity_sigma_acquired, c.velocity_sigma_acquired);
  EXPECT_EQ(read.tilt_sigma_max, c.tilt_sigma_max);
  EXPECT_EQ(read.quasi_static_accel, c.quasi_static_accel);
  EXPECT_EQ(read.quasi_static_gyro, c.quasi_static_gyro);
  EXPECT_EQ(read.quasi_static_min, c.quasi_static_min);
  EXPECT_EQ(read.max_gap, c.max_gap);
  EXPECT_EQ(read.correction_interval, c.correction_interval);
  EXPECT_EQ(read.accel_delay, c.accel_delay);
  EXPECT_EQ(read.gravity, c.gravity);
  EXPECT_EQ(read.accel_max, c.accel_max);
  EXPECT_EQ(read.gyro_max, c.gyro_max);
}

class AttitudeNodeErrors : public ::testing::TestWithParam<const char*> {
 protected:
  test_support::TempDir tmp_{"fusegraph_attitude_nodes"};
};

TEST_P(AttitudeNodeErrors, BadValuesAreConfigErrorsNamingTheKey) {
  std::vector<ImuSample> few(3);
  for (int k = 0; k < 3; ++k) {
    few[k].t = 0.01 * k;
    few[k].accel = Eigen::Vector3d(0.0, 0.0, 9.81);
  }
  const std::string log = write_log(tmp_, few);
  auto expect_error = [&](const std::string& params, const std::string& key) {
    const std::string yaml = replace_all(
        pipeline_yaml(csv_source_yaml(), GetParam(), params, {"quaternion"}), "LOG", log);
    const int att_line = 9;  // the node's line in pipeline_yaml (flow map: every key is there)
    ASSERT_NE(yaml.find("  att: {"), std::string::npos);
    try {
      test_support::build_graph(replace_all(yaml, "OUT", tmp_.path("o.csv")), tmp_.root().string(),
                                {}, "bad.yaml");
      ADD_FAILURE() << "accepted: " << params;
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(key), std::string::npos) << what;
      EXPECT_NE(what.find("bad.yaml:" + std::to_string(att_line)), std::string::npos) << what;
      EXPECT_EQ(e.where().line, att_line) << what;
    }
  };
  expect_error("tau_acc_s: -1.0", "tau_acc_s");
  expect_error("tau_acc_s: 0", "tau_acc_s");
  expect_error("gyro_noise_density: -1e-4", "gyro_noise_density");
  expect_error("rest_min_s: 0", "rest_min_s");
  expect_error("bias_random_walk: -1", "bias_random_walk");
  expect_error("initial_bias: [0.0, 0.0]", "initial_bias");
  expect_error("estimate_bias: 3", "estimate_bias");
  expect_error("tau_acc: 4", "tau_acc");  // unknown (the key is tau_acc_s)
  expect_error("acquire_s: 0", "acquire_s");
  expect_error("tilt_sigma_max: 0", "tilt_sigma_max");
  expect_error("velocity_sigma_acquired: -0.5", "velocity_sigma_acquired");
  expect_error("quasi_static_min_s: -0.1", "quasi_static_min_s");
  expect_error("correction_interval_s: -0.02", "correction_interval_s");
  expect_error("accel_delay_s: 0.2", "accel_delay_s");  // beyond ±0.1 s
  expect_error("max_gap_s: 0", "max_gap_s");
  // A good value next to them is accepted.
  EXPECT_NO_THROW(test_support::build_graph(
      replace_all(replace_all(pipeline_yaml(
                                  csv_source_yaml(), GetParam(),
                                  "tau_acc_s: 2.0, accel_delay_s: -0.003, correction_interval_s: 0",
                                  {"quaternion"}),
                              "LOG", log),
                  "OUT", tmp_.path("o.csv")),
      tmp_.root().string()));
}

INSTANTIATE_TEST_SUITE_P(Attitude, AttitudeNodeParams,
                         ::testing::Values("attitude_filter", "attitude_smoother"));
INSTANTIATE_TEST_SUITE_P(Attitude, AttitudeNodeErrors,
                         ::testing::Values("attitude_filter", "attitude_smoother"));

class AttitudeNodes : public ::testing::Test {
 protected:
  test_support::TempDir tmp_{"fusegraph_attitude_nodes"};
};

// 25 s at 100 Hz: 3 s of rest, the walk; a few rows with a NaN gyro cell, a gyro spike, rows
// with the accelerometer missing.
std::vector<ImuSample> node_log() {
  const Motion motion(walk_config(25.0), 8, 3.0);
  ImuOptions o;
  o.duration = 25.0;
  o.bias = Eigen::Vector3d(0.004, -0.006, 0.003);
  o.seed = 8;
  std::vector<ImuSample> v = simulate(motion, o);
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (k % 331 == 100) v[k].gyro(1) = std::numeric_limits<double>::quiet_NaN();
    if (k % 157 == 80) v[k].has_accel = false;
  }
  v[1200].gyro(2) = 1e154;
  return v;
}

TEST_F(AttitudeNodes, FilterNodeWritesWhatTheFilterComputes) {
  const std::vector<ImuSample> data = node_log();
  const CsvTable out = run_pipeline(
      tmp_, pipeline_yaml(csv_source_yaml(), "attitude_filter", "", {"quaternion", "gyro_bias"}),
      write_log(tmp_, data));
  ASSERT_EQ(out.rows.size(), data.size());
  const int cq = out.column("quaternion"), cb = out.column("gyro_bias");
  ASSERT_GE(cq, 0);
  ASSERT_GE(cb, 0);
  NodeLikeDriver d;
  double worst = 0.0;
  for (std::size_t k = 0; k < data.size(); ++k) {
    d.feed(data[k]);
    ASSERT_TRUE(d.filter.initialized());
    const Eigen::Vector4d q = rotation::to_wxyz(d.filter.orientation());
    for (int i = 0; i < 4; ++i) worst = std::max(worst, std::abs(out.rows[k][cq + i] - q(i)));
    for (int i = 0; i < 3; ++i) {
      worst = std::max(worst, std::abs(out.rows[k][cb + i] - d.filter.gyro_bias()(i)));
    }
    ASSERT_EQ(out.rows[k][0], data[k].t);
  }
  // Shortest exact text both ways: the node's doubles come back unchanged.
  EXPECT_EQ(worst, 0.0);
}

TEST_F(AttitudeNodes, FilterNodeInnovationIsValidExactlyAtTheCorrections) {
  // The pseudo-velocity innovation, S and NIS exist once per correction interval (20 ms: every
  // second or third sample at 100 Hz) and not during an acquisition; a row in between must not
  // repeat the last one as valid (a NIS average over the output would count each correction
  // twice and every acquisition sample as NIS 0).
  const std::vector<ImuSample> data = node_log();
  const CsvTable out = run_pipeline(
      tmp_, pipeline_yaml(csv_source_yaml(), "attitude_filter", "", {"nis", "innovation"}),
      write_log(tmp_, data));
  ASSERT_EQ(out.rows.size(), data.size());
  const int cn = out.column("nis"), ci = out.column("innovation");
  ASSERT_GE(cn, 0);
  ASSERT_GE(ci, 0);
  NodeLikeDriver d;
  int valid = 0, corrections = 0, mismatched = 0;
  double worst = 0.0, nis_sum = 0.0;
  for (std::size_t k = 0; k < data.size(); ++k) {
    const bool fed = d.feed(data[k]);
    const bool correction =
        fed && d.last_use == attitude::SampleUse::kUpdated && d.filter.corrected();
    const bool is_valid = !std::isnan(out.rows[k][cn]);
    corrections += correction;
    valid += is_valid;
    mismatched += correction != is_valid;
    if (correction && is_valid) {
      worst = std::max(worst, std::abs(out.rows[k][cn] - d.filter.nis()));
      for (int i = 0; i < 2; ++i) {
        worst = std::max(worst, std::abs(out.rows[k][ci + i] - d.filter.innovation()(i)));
      }
      nis_sum += d.filter.nis();
    }
  }
  std::printf(
      "innovation rows valid %d, corrections with an accelerometer sample %d of %zu "
      "rows, mismatched %d; mean NIS %.3f\n",
      valid, corrections, data.size(), mismatched, nis_sum / std::max(1, corrections));
  EXPECT_EQ(mismatched, 0);
  EXPECT_GT(corrections, static_cast<int>(data.size()) / 3);  // every 2nd-3rd row, after 1.5 s
  EXPECT_LT(corrections, static_cast<int>(data.size()) / 2 + 1);
  EXPECT_EQ(worst, 0.0);  // shortest exact text both ways
}

TEST_F(AttitudeNodes, SmootherNodeWritesOneRowPerInputRowEqualToTheSmoother) {
  const std::vector<ImuSample> data = node_log();
  const std::string yaml = pipeline_yaml(csv_source_yaml(), "attitude_smoother", "",
                                         {"quaternion", "gyro_bias", "gravity"});
  const std::string out_path = tmp_.path("out.csv");
  Graph g = test_support::build_graph(
      replace_all(replace_all(yaml, "LOG", write_log(tmp_, data)), "OUT", out_path),
      tmp_.root().string());
  ASSERT_EQ(g.node("att")->passes(), 2);
  const RunSummary summary = g.run();
  const CsvTable out = read_table(out_path);
  ASSERT_EQ(out.rows.size(), data.size());

  // The smoother directly, on the rows the node buffers: gyro finite and within gyro_max.
  const AttitudeFilterParams p;
  AttitudeSmoother smoother(p);
  std::vector<int> row_sample;
  int skipped = 0;
  for (const ImuSample& d : data) {
    if (!d.gyro.allFinite() || d.gyro.cwiseAbs().maxCoeff() > p.gyro_max) {
      row_sample.push_back(-1);
      ++skipped;
      continue;
    }
    AttitudeSmoother::Sample s;
    s.t = d.t;
    s.gyro = d.gyro;
    s.accel = d.accel;
    s.has_accel = d.has_accel;
    row_sample.push_back(static_cast<int>(smoother.size()));
    smoother.add(s);
  }
  smoother.smooth();
  EXPECT_EQ(skipped, 9);  // 8 NaN gyro rows and the spike
  EXPECT_EQ(test_support::report_count(summary, "att", "gyro missing or non-finite") +
                test_support::report_count(summary, "att", "gyro beyond gyro_max"),
            skipped);
  EXPECT_EQ(test_support::report_count(summary, "att", "samples smoothed"),
            static_cast<std::int64_t>(smoother.size()));
  const int cq = out.column("quaternion"), cb = out.column("gyro_bias"), cg = out.column("gravity");
  ASSERT_GE(cq, 0);
  ASSERT_GE(cb, 0);
  ASSERT_GE(cg, 0);
  double worst = 0.0, worst_truth = 0.0;
  int k = -1;
  for (std::size_t i = 0; i < data.size(); ++i) {
    if (row_sample[i] >= 0) k = row_sample[i];  // a skipped row holds the previous estimate
    ASSERT_GE(k, 0);
    const AttitudeSmoother::Estimate& e = smoother.estimate(static_cast<std::size_t>(k));
    ASSERT_TRUE(e.valid);
    const Eigen::Vector4d q = rotation::to_wxyz(e.orientation);
    for (int j = 0; j < 4; ++j) worst = std::max(worst, std::abs(out.rows[i][cq + j] - q(j)));
    for (int j = 0; j < 3; ++j) {
      worst = std::max(worst, std::abs(out.rows[i][cb + j] - e.gyro_bias(j)));
      worst = std::max(worst, std::abs(out.rows[i][cg + j] - e.lowpassed(j)));
    }
    ASSERT_EQ(out.rows[i][0], data[i].t);
    worst_truth = std::max(worst_truth, inclination_error(e.orientation, data[i].truth));
  }
  std::printf(
      "smoother node: %zu rows, %d skipped; worst |node − direct| %.2e; worst "
      "inclination error %.3f°\n",
      data.size(), skipped, worst, worst_truth / kDeg);
  EXPECT_EQ(worst, 0.0);
  EXPECT_LT(worst_truth, 3.0 * kDeg);
}

}  // namespace
}  // namespace fusegraph::attitude_test
