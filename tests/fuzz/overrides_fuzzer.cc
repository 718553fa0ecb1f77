// libFuzzer harness: `--set` overrides. The first byte picks one of the shipped pipelines; each
// further line is one `node.param=value` override, applied to it as `fusegraph run --set` does,
// then the graph is built and run on the sandbox's IMU fixture with every connected output
// checked for finiteness. Finds what a value parsed as YAML (aliases, nesting, huge numbers) does
// to the override code and to every estimator's parameter checks.
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz_support.hpp"

namespace {

const std::array<std::string, 6>& pipelines() {
  static const std::array<std::string, 6> texts = [] {
    std::array<std::string, 6> out;
    const char* names[] = {"orientation", "orientation_offline", "hybrid_robust",
                           "hybrid",      "standard_kf",         "ekf"};
    for (std::size_t i = 0; i < out.size(); ++i) {
      const std::string path = std::string(FUSEGRAPH_SOURCE_DIR) + "/configs/" + names[i] + ".yaml";
      std::ifstream in(path);
      out[i].assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
      if (out[i].empty()) {
        std::fprintf(stderr, "fuzz: cannot read %s\n", path.c_str());
        std::abort();
      }
    }
    return out;
  }();
  return texts;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using fusegraph::fuzz::Sandbox;
  if (size == 0) return 0;
  const std::string& base = pipelines()[data[0] % pipelines().size()];
  std::vector<std::string> overrides;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  for (std::size_t begin = 0; begin <= text.size() && overrides.size() < 32;) {
    const std::size_t end = std::min(text.find('\n', begin), text.size());
    if (end > begin) overrides.push_back(text.substr(begin, end - begin));
    begin = end + 1;
  }
  fusegraph::ConfigPtr root = fusegraph::parse_yaml(base, "pipeline.yaml");
  try {
    fusegraph::apply_overrides(root, overrides);
  } catch (const std::exception&) {
    return 0;  // a malformed override, reported with its text
  }
  if (!Sandbox::instance().confined(root)) return 0;
  fusegraph::fuzz::add_finite_checks(root);
  fusegraph::fuzz::build_and_run(root);
  return 0;
}
