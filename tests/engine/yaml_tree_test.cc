// The YAML reader against hostile documents (issue 13 items 1-3): every one is a ConfigError that
// names the file and line, never a crash, a hang or a memory blow-up; a big flat map parses whole.
#include <gtest/gtest.h>

#include <string>

#include "fusegraph/config_tree.hpp"

namespace fusegraph {
namespace {

std::string error_of(const std::string& yaml) {
  try {
    parse_yaml(yaml, "hostile.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(YamlTree, AnAliasThatRefersToItselfIsAnError) {
  const std::string e = error_of("a: &a [*a]\n");
  EXPECT_NE(e.find("hostile.yaml:1"), std::string::npos) << e;
  EXPECT_NE(e.find("refers to itself"), std::string::npos) << e;
}

TEST(YamlTree, BillionLaughsIsAnError) {
  // Nine levels of lists of ten aliases of the level below: 10⁹ values from ~300 bytes.
  std::string y = "l0: &l0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int level = 1; level <= 9; ++level) {
    const std::string prev = "*l" + std::to_string(level - 1);
    y += "l" + std::to_string(level) + ": &l" + std::to_string(level) + " [";
    for (int k = 0; k < 10; ++k) y += (k ? ", " : "") + prev;
    y += "]\n";
  }
  const std::string e = error_of(y);
  EXPECT_NE(e.find("hostile.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("expands to more than"), std::string::npos) << e;
}

TEST(YamlTree, DeepNestingIsAnErrorThatSaysSo) {
  const std::string y = "a: " + std::string(100, '[') + "1" + std::string(100, ']') + "\n";
  const std::string e = error_of(y);
  EXPECT_NE(e.find("nested deeper than 64"), std::string::npos) << e;
}

TEST(YamlTree, ModestAliasesStillWork) {
  const ConfigPtr c = parse_yaml("base: &b {x: 1, y: 2}\nuse: *b\n", "ok.yaml");
  ASSERT_TRUE(c->get("use"));
  ASSERT_TRUE(c->get("use")->get("y"));
  EXPECT_EQ(c->get("use")->get("y")->scalar, "2");
}

TEST(YamlTree, AFlatMapOfSixtyFourThousandKeysParsesWhole) {
  std::string y;
  for (int k = 0; k < 64000; ++k) y += "k" + std::to_string(k) + ": " + std::to_string(k) + "\n";
  const ConfigPtr c = parse_yaml(y, "big.yaml");
  ASSERT_EQ(c->map.size(), 64000u);
  EXPECT_EQ(c->map.back().second->scalar, "63999");
  // The duplicate check still names the second occurrence.
  const std::string e = error_of(y + "k17: again\n");
  EXPECT_NE(e.find("hostile.yaml:64001"), std::string::npos) << e;
  EXPECT_NE(e.find("k17: duplicate key"), std::string::npos) << e;
}

}  // namespace
}  // namespace fusegraph
