// Strict parameters: defaults, checks, types, matrices, unknown keys; each error names the line.
#include <gtest/gtest.h>

#include "fusegraph/params.hpp"

namespace fusegraph {
namespace {

Params params(const std::string& yaml) {
  return Params(parse_yaml(yaml, "p.yaml"), "node", "/base");
}

// The call must throw a ConfigError at `line` containing `fragment`.
template <typename F>
void expect_error(F&& f, int line, const std::string& fragment) {
  try {
    f();
    FAIL() << "no error; expected " << fragment;
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.where().line, line) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(Params, DefaultsWhenAbsentAndValuesWhenPresent) {
  Params p = params("a: 2.5\nn: 7\nflag: true\nname: best\n");
  EXPECT_DOUBLE_EQ(p.number("a", 1.0, "a"), 2.5);
  EXPECT_DOUBLE_EQ(p.number("b", 1.0, "b"), 1.0);
  EXPECT_EQ(p.integer("n", 0, "n"), 7);
  EXPECT_TRUE(p.boolean("flag", false, "f"));
  EXPECT_EQ(p.text("name", "end", "fit", {"end", "best"}), "best");
  EXPECT_FALSE(p.optional_number("c", "c").has_value());
  EXPECT_NO_THROW(p.check_all_used());
}

TEST(Params, ChecksNameLineAndKey) {
  Params p = params("a: -1\nb: x\nn: 2.5\nfit: middle\nflag: maybe\n");
  expect_error([&] { p.number("a", 1.0, "a", Check::positive()); }, 1, "node.a: must be > 0");
  expect_error([&] { p.number("b", 1.0, "b"); }, 2, "expected a number, got \"x\"");
  expect_error([&] { p.integer("n", 1, "n"); }, 3, "expected an integer");
  expect_error([&] { p.text("fit", "end", "f", {"end", "best"}); }, 4, "not one of: end best");
  expect_error([&] { p.boolean("flag", false, "f"); }, 5, "expected true or false");
}

TEST(Params, UnknownKeyIsAnError) {
  Params p = params("kappa: 3\nkapa: 4\n");
  p.number("kappa", 3.0, "gate");
  expect_error([&] { p.check_all_used(); }, 2, "node.kapa: unknown parameter (known: kappa)");
}

TEST(Params, NestedMapsAreCheckedToo) {
  Params p = params("cols:\n  a: 1\n  b: 2\n");
  Params c = p.child("cols", "columns");
  c.number("a", 0, "a");
  expect_error([&] { p.check_all_used(); }, 3, "node.cols.b: unknown parameter");
}

TEST(Params, MatricesScalarsAndChecks) {
  Params p = params(
      "I: 2\nM: [[1, 2], [3, 4]]\nS: [[2, 1], [1, 2]]\nN: [[1, 2], [2, 1]]\nv: [1, 2, 3]\n"
      "R: [[1, 2], [3]]\n");
  const Eigen::MatrixXd i = p.matrix("I", "", {.rows = 3, .cols = 3});
  EXPECT_TRUE(i.isApprox(2.0 * Eigen::Matrix3d::Identity()));
  EXPECT_EQ(p.matrix("M", "")(1, 0), 3.0);
  EXPECT_EQ(p.matrix("S", "", {.spd = true})(0, 1), 1.0);
  EXPECT_EQ(p.matrix("v", "").rows(), 3);
  expect_error([&] { p.matrix("M", "", {.symmetric = true}); }, 2, "not symmetric");
  expect_error([&] { p.matrix("N", "", {.spd = true}); }, 4, "not positive definite");
  expect_error([&] { p.matrix("M", "", {.rows = 3, .cols = 3}); }, 2, "expected 3x3, got 2x2");
  expect_error([&] { p.matrix("R", ""); }, 6, "row 2 does not have 2 entries");
  expect_error([&] { p.matrix("missing", ""); }, 1, "required matrix is missing");
}

TEST(Params, PathsResolveAgainstTheConfigFolder) {
  Params p = params("in: data/x.csv\nabs: /tmp/y.csv\n");
  EXPECT_EQ(p.path("in", ""), "/base/data/x.csv");
  EXPECT_EQ(p.path("abs", ""), "/tmp/y.csv");
  expect_error([&] { p.path("nope", ""); }, 1, "required path is missing");
}

TEST(Params, QuotedNumbersAreStringsNotNumbers) {
  Params p = params("a: \"3\"\n");
  expect_error([&] { p.number("a", 0, ""); }, 1, "expected a number");
}

TEST(Params, DescribeModeDocumentsEveryParameter) {
  Params p = Params::describe();
  EXPECT_DOUBLE_EQ(p.number("kappa", 3.0, "gate", Check::positive(), "σ"), 3.0);
  p.path("path", "input file");
  ASSERT_EQ(p.docs().size(), 2u);
  EXPECT_EQ(p.docs()[0].key, "kappa");
  EXPECT_EQ(p.docs()[0].default_value, "3");
  EXPECT_EQ(p.docs()[0].unit, "σ");
  EXPECT_TRUE(p.docs()[1].required);
}

}  // namespace
}  // namespace fusegraph
