// Graph builder checks (each error with its YAML line), scheduling order, feedback through a
// delay, --set overrides. Plugins are linked statically (basic + the test nodes).
#include "fusegraph/graph.hpp"

#include <gtest/gtest.h>

#include <initializer_list>
#include <string>
#include <string_view>

#include "fusegraph_test_support.hpp"
#include "graph_test_nodes.hpp"

namespace fusegraph {
namespace {

Graph build(const std::string& yaml, const std::vector<std::string>& overrides = {}) {
  return test_support::build_graph(yaml, ".", overrides);
}

// Building must fail with a ConfigError at `line` whose message contains `fragment`.
void expect_error(const std::string& yaml, int line, const std::string& fragment,
                  const std::vector<std::string>& overrides = {}) {
  try {
    build(yaml, overrides);
    FAIL() << "no error; expected: " << fragment;
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.where().line, line) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("test.yaml"), std::string::npos) << e.what();
  }
}

// YAML of `nodes` (one a line from line 2) and, after a "connections:" line, `connections` (one
// a line; none: no connections key), so that an error's line is easy to count.
std::string graph_yaml(std::initializer_list<std::string_view> nodes,
                       std::initializer_list<std::string_view> connections = {}) {
  std::string y = "nodes:\n";
  for (const std::string_view node : nodes) y += "  " + std::string(node) + "\n";
  if (connections.size() > 0) y += "connections:\n" + test_support::connection_lines(connections);
  return y;
}

testing::Recorder& recorder(const Graph& g, const char* name) {
  return *dynamic_cast<testing::Recorder*>(g.node(name));
}

constexpr const char* kChain = R"(nodes:
  src:  {type: test_ramp, params: {n: 5}}
  g:    {type: gain, params: {type: scalar, k: [3], b: [1]}}
  rec:  {type: test_recorder}
connections:
  - src.y -> g.in
  - g.out -> rec.in
)";

TEST(Graph, RunsAChainAndComputesClosedForm) {
  Graph g = build(kChain);
  const RunSummary s = g.run();
  EXPECT_EQ(s.samples, 5);
  const auto& rec = recorder(g, "rec");
  ASSERT_EQ(rec.values.size(), 5u);
  for (int k = 0; k < 5; ++k) {
    ASSERT_EQ(rec.values[k].size(), 1u);
    EXPECT_DOUBLE_EQ(rec.values[k][0], 3.0 * k + 1.0);
    EXPECT_DOUBLE_EQ(rec.stamps[k], 0.01 * k);
  }
}

TEST(Graph, InvalidSamplesPropagateAsInvalid) {
  Graph g = build(kChain, {"src.gap=2"});
  g.run();
  const auto& rec = recorder(g, "rec");
  ASSERT_EQ(rec.values.size(), 5u);
  EXPECT_FALSE(rec.values[0].empty());
  EXPECT_TRUE(rec.values[1].empty());  // k = 1 is the 2nd sample: invalid
  EXPECT_FALSE(rec.values[2].empty());
  EXPECT_TRUE(rec.values[3].empty());
}

TEST(Graph, SetOverrideChangesAParameter) {
  Graph g = build(kChain, {"g.k=[-2]", "src.n=3"});
  EXPECT_EQ(g.run().samples, 3);
  EXPECT_DOUBLE_EQ(recorder(g, "rec").values[2][0], -2.0 * 2 + 1.0);
}

TEST(Graph, SetOverrideOfUnknownParameterNamesTheOverride) {
  try {
    build(kChain, {"g.kk=2"});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("--set g.kk=2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("unknown parameter"), std::string::npos) << e.what();
  }
  EXPECT_THROW(build(kChain, {"nosuch.k=2"}), ConfigError);
  EXPECT_THROW(build(kChain, {"g.k"}), ConfigError);
}

TEST(Graph, SchedulesInTopologicalOrderNotFileOrder) {
  // Written sink-first: the scheduler must still run src, a, b, rec in data order; among the
  // nodes that are ready, the one written first goes first (a before side).
  Graph g = build(R"(nodes:
  rec:  {type: test_recorder}
  b:    {type: gain, params: {type: scalar, k: 2}}
  a:    {type: gain, params: {type: scalar}}
  src:  {type: test_ramp, params: {n: 2}}
  side: {type: test_recorder}
connections:
  - b.out -> rec.in
  - a.out -> b.in
  - src.y -> a.in
  - src.y -> side.in
)");
  EXPECT_EQ(g.order(), (std::vector<std::string>{"src", "a", "b", "rec", "side"}));
  testing::Recorder::log().clear();
  g.run();
  EXPECT_EQ(testing::Recorder::log(), (std::vector<std::string>{"rec", "side", "rec", "side"}));
  EXPECT_DOUBLE_EQ(recorder(g, "rec").values[1][0], 2.0);
}

TEST(Graph, DelayClosesAFeedbackLoop) {
  // acc[k] = acc[k-1] + y[k] with acc[-1] = 0: the running sum k(k+1)/2.
  Graph g = build(R"(nodes:
  src: {type: test_ramp, params: {n: 6}}
  add: {type: sum, params: {type: scalar}}
  z:   {type: delay, params: {type: scalar, initial: [0]}}
  rec: {type: test_recorder}
connections:
  - src.y -> add.in0
  - z.out -> add.in1
  - add.out -> z.in
  - add.out -> rec.in
)");
  g.run();
  const auto& rec = recorder(g, "rec");
  for (int k = 0; k < 6; ++k) EXPECT_DOUBLE_EQ(rec.values[k][0], k * (k + 1) / 2.0) << k;
}

TEST(GraphErrors, DuplicateNodeName) {
  expect_error(graph_yaml({"a: {type: test_ramp}", "a: {type: test_recorder}"}), 3,
               "duplicate key");
}

TEST(GraphErrors, UnknownType) {
  expect_error(graph_yaml({"a: {type: test_ramp}", "b: {type: no_such_type}"}), 3,
               "unknown node type 'no_such_type'");
}

TEST(GraphErrors, UnknownPort) {
  expect_error(graph_yaml({"a: {type: test_ramp}", "b: {type: test_recorder}"},
                          {"a.y -> b.in", "a.nope -> b.in"}),
               6, "has no output 'nope'");
  expect_error(graph_yaml({"a: {type: test_ramp}", "b: {type: test_recorder}"}, {"a.y -> b.inn"}),
               5, "has no input 'inn'");
}

TEST(GraphErrors, TypeAndDimensionMismatch) {
  expect_error(graph_yaml({"a: {type: test_ramp}", "g: {type: gain, params: {type: scalar}}",
                           "r: {type: test_recorder}"},
                          {"a.v -> g.in", "g.out -> r.in"}),
               6, "type mismatch: a.v is vector3 (dimension 3)");
  expect_error(graph_yaml({"a: {type: test_ramp}", "g: {type: gain, params: {type: euler}}",
                           "r: {type: test_recorder}"},
                          {"g.out -> r.in", "a.v -> g.in"}),
               7, "takes euler");
}

TEST(GraphErrors, UnconnectedInput) {
  expect_error(graph_yaml({"a: {type: test_ramp}", "g: {type: gain, params: {type: scalar}}",
                           "r: {type: test_recorder}"},
                          {"g.out -> r.in"}),
               3, "input 'in' (scalar (dimension 1)) is not connected");
}

TEST(GraphErrors, TwoWritersIntoOneInput) {
  expect_error(graph_yaml({"a: {type: test_ramp}", "r: {type: test_recorder}"},
                          {"a.y -> r.in", "a.v -> r.in"}),
               6, "two writers into r.in (the first at line 5)");
}

TEST(GraphErrors, Cycle) {
  expect_error(graph_yaml({"src: {type: test_ramp}", "a: {type: sum, params: {type: scalar}}",
                           "b: {type: gain, params: {type: scalar}}"},
                          {"src.y -> a.in0", "a.out -> b.in", "b.out -> a.in1"}),
               8, "cycle a -> b -> a (insert a 'delay' node");
}

// Issue 13 item 10: the message named every node downstream of the cycle too. Only the cycle is
// named, in its order, at the connection that closes it.
TEST(GraphErrors, CycleNamesOnlyTheNodesOnIt) {
  expect_error(graph_yaml({"src: {type: test_ramp}", "a: {type: sum, params: {type: scalar}}",
                           "b: {type: gain, params: {type: scalar}}",
                           "c: {type: gain, params: {type: scalar}}",
                           "after: {type: gain, params: {type: scalar}}"},
                          {"src.y -> a.in0", "a.out -> b.in", "b.out -> c.in", "c.out -> after.in",
                           "c.out -> a.in1"}),
               12, "connections: cycle a -> b -> c -> a (");
}

TEST(GraphErrors, BadParameterNamesLineAndKey) {
  expect_error(R"(nodes:
  src: {type: test_ramp,
        params: {n: -3}}
)",
               3, "nodes.src.params.n: must be >= 0 (got -3)");
  expect_error(R"(nodes:
  src:
    type: test_ramp
    params:
      dt: fast
)",
               5, "nodes.src.params.dt: expected a number, got \"fast\"");
  expect_error(R"(nodes:
  src:
    type: test_ramp
    params:
      n: 3
      nn: 4
)",
               6, "nodes.src.params.nn: unknown parameter (known: n, gap, dt)");
}

TEST(GraphErrors, MalformedStructure) {
  expect_error("nodes: [1, 2]\n", 1, "expected a map of nodes");
  expect_error("nodes:\n  a: {type: test_ramp}\nconnection: []\n", 3, "unknown key");
  expect_error("nodes:\n  a: {type: test_ramp}\nconnections:\n  - a.y => b.in\n", 4,
               "expected 'node.output -> node.input'");
  expect_error("nodes:\n  r: {type: test_recorder}\n", 2, "no source node");
  expect_error("nodes: {a: {type: test_ramp}\n", 2, "YAML syntax error");
}

TEST(Graph, DescribeAndDotListNodesAndEdges) {
  const Graph g = build(kChain);
  const std::string text = g.describe();
  EXPECT_NE(text.find("g (gain)"), std::string::npos) << text;
  EXPECT_NE(text.find("src.y -> g.in"), std::string::npos) << text;
  const std::string dot = g.dot();
  EXPECT_NE(dot.find("\"src\" -> \"g\""), std::string::npos) << dot;
}

}  // namespace
}  // namespace fusegraph
