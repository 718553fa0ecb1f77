// libFuzzer harness: a YAML graph config (the bytes), parsed, built and run on the sandbox's IMU
// fixture, with every connected output checked for finiteness after every step. Finds crashes
// and memory errors in the YAML reader, the graph builder, Params and every plugin's configure,
// start and step. Seeds: configs/ and tests/fuzz/corpus/graph (tests/fuzz/README.md).
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using fusegraph::fuzz::Sandbox;
  fusegraph::ConfigPtr root;
  try {
    root =
        fusegraph::parse_yaml(std::string(reinterpret_cast<const char*>(data), size), "fuzz.yaml");
  } catch (const std::exception&) {
    return 0;  // a syntax error with its message
  }
  if (!Sandbox::instance().confined(root)) return 0;
  fusegraph::fuzz::add_finite_checks(root);
  fusegraph::fuzz::build_and_run(root);
  return 0;
}
