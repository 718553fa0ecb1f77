// The parameters and ports of attitude_filter and attitude_smoother:
//  - every parameter `fusegraph plugins TYPE` lists (describe mode) has the default of
//    AttitudeFilterParams{}, and nothing is listed that the struct does not hold;
//  - every numeric parameter outside its range (README "Parameters": a time, a noise density,
//    a σ, a threshold or a sensor range is positive; a random walk, a σ that may vanish and an
//    interval that may be 0 are non-negative; the accelerometer delay is within ±0.1 s) is a
//    configuration error that names the file, the line and the key, and the value at the edge of
//    the range is accepted;
//  - the ports are those of the README's table (names, types, optional inputs).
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
#include "fusegraph/registry.hpp"

namespace fusegraph::attitude_test {
namespace {

using attitude::AttitudeFilterParams;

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
      {"stuck_s", {c.stuck_time}},
      {"gyro_spike", {c.gyro_spike}},
      {"shock_accel", {c.shock_accel}},
      {"shock_width_s", {c.shock_width}},
      {"correction_interval_s", {c.correction_interval}},
      {"accel_delay_s", {c.accel_delay}},
      {"gyro_latency_s", {c.gyro_latency}},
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
  EXPECT_EQ(listed.size(), 31u);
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
  EXPECT_EQ(read.shock_accel, c.shock_accel);
  EXPECT_EQ(read.shock_width, c.shock_width);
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

// A key, a value beyond its range, and the value at the edge of the range (accepted).
struct Bound {
  const char* key;
  const char* bad;
  const char* edge;
};

// From the meaning of each parameter (README "Parameters"), not from attitude_params.cc.
std::vector<Bound> bounds() {
  std::vector<Bound> b;
  for (const char* key :
       {"tau_acc_s", "gyro_noise_density", "bias_sigma_init", "bias_max", "rest_velocity_noise",
        "rest_bias_noise", "rest_gyro_threshold", "rest_accel_threshold", "rest_min_s",
        "rest_filter_s", "acquire_s", "tilt_sigma_max", "quasi_static_accel", "quasi_static_gyro",
        "max_gap_s", "gravity", "accel_max", "gyro_max", "shock_width_s"}) {
    b.push_back({key, "0", "1e-9"});  // positive
  }
  for (const char* key : {"bias_random_walk", "velocity_sigma_acquired", "quasi_static_min_s",
                          "correction_interval_s", "stuck_s", "gyro_spike", "shock_accel"}) {
    b.push_back({key, "-1e-9", "0"});  // non-negative
  }
  b.push_back({"accel_delay_s", "0.1000001", "0.1"});
  b.push_back({"accel_delay_s", "-0.1000001", "-0.1"});
  b.push_back({"gyro_latency_s", "0.1000001", "0.1"});
  b.push_back({"gyro_latency_s", "-0.1000001", "-0.1"});
  b.push_back({"tau_acc_s", "-4", "4"});
  b.push_back({"initial_bias", "[0.0, 0.0]", "[0.0, 0.0, 0.0]"});  // 3 numbers
  b.push_back({"estimate_bias", "3", "false"});                    // a bool
  b.push_back({"rest_updates", "maybe", "true"});
  return b;
}

TEST_P(AttitudeNodeErrors, EveryOutOfRangeValueIsAConfigErrorNamingTheKey) {
  std::vector<ImuSample> few(3);
  for (int k = 0; k < 3; ++k) {
    few[k].t = 0.01 * k;
    few[k].accel = Eigen::Vector3d(0.0, 0.0, 9.81);
  }
  const std::string log = write_log(tmp_, few);
  auto yaml_of = [&](const std::string& params) {
    return replace_all(
        replace_all(pipeline_yaml(csv_source_yaml(), GetParam(), params, {"quaternion"}), "LOG",
                    log),
        "OUT", tmp_.path("o.csv"));
  };
  const int att_line = 9;  // the node's line in pipeline_yaml (a flow map: every key is on it)
  ASSERT_NE(yaml_of("").find("  att: {"), std::string::npos);
  auto expect_error = [&](const std::string& params, const std::string& key) {
    try {
      test_support::build_graph(yaml_of(params), tmp_.root().string(), {}, "bad.yaml");
      ADD_FAILURE() << "accepted: " << params;
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(key), std::string::npos) << what;
      EXPECT_NE(what.find("bad.yaml:" + std::to_string(att_line)), std::string::npos) << what;
      EXPECT_EQ(e.where().line, att_line) << what;
    }
  };
  std::set<std::string> covered;
  for (const Bound& b : bounds()) {
    expect_error(std::string(b.key) + ": " + b.bad, b.key);
    EXPECT_NO_THROW(test_support::build_graph(yaml_of(std::string(b.key) + ": " + b.edge),
                                              tmp_.root().string()))
        << b.key << ": " << b.edge;
    covered.insert(b.key);
  }
  // Every listed parameter has its bounds checked here.
  EXPECT_EQ(covered.size(), expected_defaults().size());
  for (const auto& [key, value] : expected_defaults()) EXPECT_TRUE(covered.count(key)) << key;
  expect_error("tau_acc: 4", "tau_acc");  // unknown (the key is tau_acc_s)
}

// The README's port table: (name, type, optional) of each input and output.
struct PortRow {
  std::string name, type;
  bool optional;
};

std::vector<PortRow> readme_inputs() {
  return {{"gyro", "vector3", false}, {"accel", "vector3", false}, {"qri", "flag", true}};
}

std::vector<PortRow> readme_outputs(const std::string& type) {
  std::vector<PortRow> out = {{"quaternion", "quaternion", false},
                              {"euler", "euler", false},
                              {"gyro_bias", "vector3", false}};
  if (type == "attitude_filter") {
    out.push_back({"tilt_covariance", "covariance<2>", false});
    out.push_back({"rest", "flag", false});
    out.push_back({"innovation", "vector<2>", false});
    out.push_back({"S", "covariance<2>", false});
    out.push_back({"nis", "scalar", false});
  } else {
    out.push_back({"gravity", "vector3", false});
  }
  return out;
}

class AttitudeNodePorts : public ::testing::TestWithParam<const char*> {};

TEST_P(AttitudeNodePorts, AreThoseOfTheReadme) {
  NodePtr node = test_support::static_registry().create(GetParam());
  Params params = Params::describe();
  Ports ports;
  node->configure(params, ports);
  auto rows = [](const std::vector<Ports::Declared>& declared) {
    std::map<std::string, std::pair<std::string, bool>> m;
    for (const Ports::Declared& d : declared) m[d.name] = {d.type.name, d.optional};
    return m;
  };
  auto expected = [](const std::vector<PortRow>& table) {
    std::map<std::string, std::pair<std::string, bool>> m;
    for (const PortRow& r : table) m[r.name] = {r.type, r.optional};
    return m;
  };
  EXPECT_EQ(rows(ports.inputs()), expected(readme_inputs()));
  EXPECT_EQ(rows(ports.outputs()), expected(readme_outputs(GetParam())));
  for (const Ports::Declared& d : ports.outputs()) {
    EXPECT_EQ(d.fixed_dim, types::by_name(d.type.name).dim) << d.name;
  }
}

INSTANTIATE_TEST_SUITE_P(Attitude, AttitudeNodeParams,
                         ::testing::Values("attitude_filter", "attitude_smoother"));
INSTANTIATE_TEST_SUITE_P(Attitude, AttitudeNodeErrors,
                         ::testing::Values("attitude_filter", "attitude_smoother"));
INSTANTIATE_TEST_SUITE_P(Attitude, AttitudeNodePorts,
                         ::testing::Values("attitude_filter", "attitude_smoother"));

}  // namespace
}  // namespace fusegraph::attitude_test
