// fusegraph::Pipeline and the `input` node with small nodes (basic's gain, sum): values and stamps
// pass through, missing or non-finite samples stay invalid downstream, names and config errors
// are reported with what is known, and skipped cycles are counted.
#include "fusegraph/pipeline.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "fusegraph/plugin.hpp"
#include "fusegraph_test_support.hpp"

namespace fusegraph {
namespace {

using test_support::static_graph_options;

// u (vector3) → gain k = [2, 3, -1] → out; v (scalar) from a second input node.
const char* kGainYaml = R"(nodes:
  imu:
    type: input
    params:
      outputs:
        u: {type: vector3}
        w: {size: 2}
  gain: {type: gain, params: {k: [2, 3, -1]}}
connections:
  - imu.u -> gain.in
)";

Pipeline gain_pipeline(std::vector<std::string> overrides = {}) {
  return Pipeline::from_yaml(kGainYaml, "gain.yaml", ".",
                             static_graph_options(std::move(overrides)));
}

TEST(Pipeline, ValuesAndStampsPassThrough) {
  Pipeline p = gain_pipeline();
  Pipeline::Input u = p.input("imu.u");
  Pipeline::Input w = p.input("imu.w");
  Pipeline::Output out = p.output("gain.out");
  Pipeline::Output w_out = p.output("imu.w");
  EXPECT_EQ(u.dim(), 3);
  EXPECT_EQ(u.type().name, "vector3");
  EXPECT_EQ(w.type().name, "vector<2>");
  EXPECT_EQ(out.dim(), 3);
  EXPECT_EQ(p.input_names(), (std::vector<std::string>{"imu.u", "imu.w"}));

  for (int k = 0; k < 5; ++k) {
    const double t = 0.01 * k;
    u.set(Eigen::Vector3d(1.0 + k, -2.0, 0.5), t - 0.002);    // a stamp of its own
    w.set(std::vector<double>{4.0, static_cast<double>(k)});  // stamped with the step's time
    ASSERT_TRUE(p.step(t));
    ASSERT_TRUE(out.valid());
    EXPECT_EQ(out.stamp(), t - 0.002);
    EXPECT_EQ(out[0], 2.0 * (1.0 + k));
    EXPECT_EQ(out[1], -6.0);
    EXPECT_EQ(out[2], -0.5);
    ASSERT_TRUE(w_out.valid());
    EXPECT_EQ(w_out.stamp(), t);
    EXPECT_EQ(w_out.value(), Eigen::Vector2d(4.0, k));
  }
  EXPECT_EQ(p.summary().samples, 5);
}

TEST(Pipeline, InPlaceWritingThroughValues) {
  Pipeline p = gain_pipeline();
  Pipeline::Input u = p.input("imu.u");
  Pipeline::Output out = p.output("gain.out");
  u.values() << 1.0, 1.0, 1.0;
  u.mark(0.5);
  p.step(1.0);
  ASSERT_TRUE(out.valid());
  EXPECT_EQ(out.stamp(), 0.5);
  EXPECT_EQ(out.value(), Eigen::Vector3d(2.0, 3.0, -1.0));
}

TEST(Pipeline, MissingAndNonFiniteSamplesStayInvalidDownstream) {
  Pipeline p = gain_pipeline();
  Pipeline::Input u = p.input("imu.u");
  Pipeline::Output out = p.output("gain.out");
  Pipeline::Output w_out = p.output("imu.w");

  u.set(Eigen::Vector3d(1.0, 2.0, 3.0));
  p.step(0.0);
  ASSERT_TRUE(out.valid());
  EXPECT_FALSE(w_out.valid());  // never set

  p.step(0.01);  // nothing set: consumed last cycle, so invalid now (not the old value)
  EXPECT_FALSE(out.valid());

  u.set(Eigen::Vector3d(1.0, 2.0, 3.0));
  u.set_invalid();  // withdrawn before the step
  p.step(0.02);
  EXPECT_FALSE(out.valid());

  const double nan = std::numeric_limits<double>::quiet_NaN();
  u.set(Eigen::Vector3d(1.0, nan, 3.0));
  p.step(0.03);
  EXPECT_FALSE(out.valid());
  u.set(Eigen::Vector3d(1.0, std::numeric_limits<double>::infinity(), 3.0));
  p.step(0.04);
  EXPECT_FALSE(out.valid());

  u.set(Eigen::Vector3d(0.5, 0.5, 0.5));
  p.step(0.05);
  ASSERT_TRUE(out.valid());
  EXPECT_EQ(out.value(), Eigen::Vector3d(1.0, 1.5, -0.5));

  const RunSummary s = p.summary();
  EXPECT_EQ(test_support::report_count(s, "imu", "u missing"), 2);
  EXPECT_EQ(test_support::report_count(s, "imu", "u non-finite"), 2);
  EXPECT_EQ(test_support::report_count(s, "imu", "w missing"), 6);
}

TEST(Pipeline, ASecondInputNodeIsSteppedLikeAnySource) {
  const char* yaml = R"(nodes:
  a: {type: input, params: {outputs: {x: {type: vector3}}}}
  b: {type: input, params: {outputs: {x: {type: vector3}}}}
  add: {type: sum}
connections:
  - a.x -> add.in0
  - b.x -> add.in1
)";
  Pipeline p = Pipeline::from_yaml(yaml, "sum.yaml", ".", static_graph_options());
  Pipeline::Input a = p.input("a");  // a node with one port: the node's name is enough
  Pipeline::Input b = p.input("b.x");
  Pipeline::Output sum = p.output("add.out");
  a.set(Eigen::Vector3d(1, 2, 3));
  b.set(Eigen::Vector3d(10, 20, 30));
  p.step(1.0);
  ASSERT_TRUE(sum.valid());
  EXPECT_EQ(sum.value(), Eigen::Vector3d(11, 22, 33));
  a.set(Eigen::Vector3d(1, 2, 3));  // b has no sample this cycle
  p.step(2.0);
  EXPECT_FALSE(sum.valid());
}

TEST(Pipeline, StepsWhoseTimeDoesNotIncreaseAreSkippedAndCounted) {
  Pipeline p = gain_pipeline();
  Pipeline::Input u = p.input("imu.u");
  Pipeline::Output out = p.output("gain.out");
  u.set(Eigen::Vector3d(1, 1, 1));
  EXPECT_TRUE(p.step(1.0));
  u.set(Eigen::Vector3d(5, 5, 5));
  EXPECT_FALSE(p.step(1.0));  // repeated
  EXPECT_FALSE(p.step(std::numeric_limits<double>::quiet_NaN()));
  EXPECT_EQ(out.value(), Eigen::Vector3d(2, 3, -1));  // unchanged by the skipped cycles
  EXPECT_TRUE(p.step(1.5));
  EXPECT_FALSE(out.valid());  // the value staged for the skipped cycle was dropped with it
  EXPECT_EQ(p.summary().samples, 2);
  EXPECT_EQ(test_support::report_count(p.summary(), "imu", "steps skipped"), 2);

  p.reset();
  EXPECT_EQ(p.summary().samples, 0);
  u.set(Eigen::Vector3d(1, 1, 1));
  EXPECT_TRUE(p.step(0.0));  // after reset, time starts over
  EXPECT_TRUE(out.valid());
}

TEST(Pipeline, UnknownNamesListWhatExists) {
  Pipeline p = gain_pipeline();
  try {
    p.input("imu.uu");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("no input 'imu.uu' in gain.yaml"), std::string::npos) << m;
    EXPECT_NE(m.find("did you mean 'imu.u'?"), std::string::npos) << m;
    EXPECT_NE(m.find("imu.w"), std::string::npos) << m;
  }
  EXPECT_THROW(p.input("gain.out"), std::invalid_argument);  // not an input node
  EXPECT_THROW(p.input("imu"), std::invalid_argument);       // two ports: name one
  try {
    p.output("gain.outt");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("no output 'gain.outt' in gain.yaml; did you mean 'gain.out'?"),
              std::string::npos)
        << m;
  }
  EXPECT_THROW(p.output("nowhere.out"), std::invalid_argument);
  Pipeline::Input u = p.input("imu.u");
  EXPECT_THROW(u.set(std::vector<double>{1.0, 2.0}), std::invalid_argument);  // wrong size
  EXPECT_THROW(u.set(Eigen::Vector2d(1.0, 2.0), 0.0), std::invalid_argument);
}

TEST(Pipeline, AnOutputNobodyReadsCannotBeAskedForAfterStart) {
  Pipeline p = gain_pipeline();
  p.start();
  EXPECT_THROW(p.output("imu.w"), std::logic_error);
  EXPECT_NO_THROW(p.output("imu.u"));  // read by the graph anyway
}

void expect_config_error(const std::string& yaml, int line, const std::string& key,
                         const std::string& text) {
  try {
    Pipeline::from_yaml(yaml, "bad.yaml", ".", static_graph_options());
    ADD_FAILURE() << "no ConfigError for " << key;
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.where().file, "bad.yaml");
    EXPECT_EQ(e.where().line, line) << e.what();
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
  }
}

TEST(Pipeline, ConfigErrorsNameFileLineAndKey) {
  expect_config_error(
      "nodes:\n  imu:\n    type: input\n    params:\n      outputs:\n"
      "        u: {type: vectr3}\n",
      6, "nodes.imu.params.outputs.u.type", "unknown port type 'vectr3'");
  expect_config_error(
      "nodes:\n  imu:\n    type: input\n    params:\n      outputs:\n"
      "        u: {type: vector3, size: 4}\n",
      6, "nodes.imu.params.outputs.u.size", "has 3 components");
  expect_config_error("nodes:\n  imu: {type: input, params: {outputs: {u: {}}}}\n", 2,
                      "nodes.imu.params.outputs.u", "give the port a 'type'");
  expect_config_error("nodes:\n  imu: {type: input, params: {outputs: {}}}\n", 2,
                      "nodes.imu.params.outputs", "at least one output");
  expect_config_error("nodes:\n  imu: {type: input}\n", 2, "nodes.imu.params.outputs",
                      "at least one output");
  expect_config_error(
      "nodes:\n  imu: {type: input, params: {outputs: {u: {type: vector3}}, "
      "rate: 3}}\n",
      2, "nodes.imu.params.rate", "unknown parameter");
  // The clock (the first source) must be a host input.
  expect_config_error(
      "nodes:\n  file:\n    type: csv_source\n    params:\n      path: x.csv\n"
      "      outputs: {a: {type: scalar, columns: [a]}}\n"
      "  imu: {type: input, params: {outputs: {u: {type: vector3}}}}\n",
      3, "nodes.file", "its first source must be an 'input' node, not csv_source");
}

TEST(Pipeline, APlainGraphSaysWhereInputNodesBelong) {
  Registry fresh;  // without `input`, as `fusegraph run` has it
  fresh.add_static(detail::local_manifest());
  GraphOptions o;
  o.registry = &fresh;
  o.scan_plugins = false;
  try {
    Graph::from_yaml(kGainYaml, "gain.yaml", ".", o);
    ADD_FAILURE() << "no throw";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.where().line, 3);
    EXPECT_EQ(e.key(), "nodes.imu.type");
    EXPECT_NE(std::string(e.what()).find("fusegraph::Pipeline"), std::string::npos) << e.what();
  }
  // A registry a Pipeline has used knows `input`; a plain graph still cannot run one (its clock
  // would never end).
  Pipeline p = gain_pipeline();
  Graph g = test_support::build_graph(kGainYaml, ".", {}, "gain.yaml");
  try {
    g.run();
    ADD_FAILURE() << "no throw";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "nodes.imu");
    EXPECT_NE(std::string(e.what()).find("fusegraph::Pipeline"), std::string::npos) << e.what();
  }
}

TEST(Pipeline, FromFileAppliesOverrides) {
  test_support::TempDir dir("fusegraph_pipeline");
  const std::string path = dir.write("gain.yaml", kGainYaml);
  GraphOptions o = static_graph_options({"gain.k=[1, 1, 1]"});
  Pipeline p = Pipeline::from_file(path, o);
  Pipeline::Input u = p.input("imu.u");
  Pipeline::Output out = p.output("gain.out");
  u.set(Eigen::Vector3d(4, 5, 6));
  p.step(0.0);
  EXPECT_EQ(out.value(), Eigen::Vector3d(4, 5, 6));
  // The handles survive a move of the Pipeline.
  Pipeline moved = std::move(p);
  u.set(Eigen::Vector3d(7, 8, 9));
  moved.step(1.0);
  EXPECT_EQ(out.value(), Eigen::Vector3d(7, 8, 9));
}

}  // namespace
}  // namespace fusegraph
