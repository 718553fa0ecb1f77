// libFuzzer harness: the bytes are an IMU log (plain CSV, or gzip when they start with its magic
// number), read twice by CsvReader, with and without its read-ahead thread, and then through the
// recommended pipeline (configs/orientation.yaml) with every connected output checked for
// finiteness. The two reads must agree exactly, rows, values (NaN bits included), line numbers
// and the error that ends them, or the harness aborts. The first byte picks the read buffer
// (64 B to 8 KiB, the longest line accepted), so block boundaries fall everywhere.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fusegraph/io/csv.hpp"
#include "fuzz_support.hpp"

namespace {

struct Reading {
  std::vector<std::string> header;
  std::vector<std::int64_t> lines;
  std::vector<double> values;
  std::int64_t skipped = 0;
  std::string error;
  bool operator==(const Reading& o) const {
    return header == o.header && lines == o.lines && skipped == o.skipped && error == o.error &&
           values.size() == o.values.size() &&
           (values.empty() ||
            std::memcmp(values.data(), o.values.data(), values.size() * sizeof(double)) == 0);
  }
};

Reading read(const std::string& path, std::size_t buffer, bool read_ahead, bool skip_bad) {
  Reading r;
  fusegraph::CsvReadOptions o;
  o.buffer_bytes = buffer;
  o.read_ahead = read_ahead;
  o.skip_bad_rows = skip_bad;
  o.allow_empty = true;
  try {
    fusegraph::CsvReader reader(path, o);
    r.header = reader.header();
    while (reader.next()) {
      r.lines.push_back(reader.line());
      for (double v : reader.values()) r.values.push_back(v);
    }
    r.skipped = reader.skipped_rows();
  } catch (const std::exception& e) {
    r.error = e.what();
  }
  return r;
}

const std::string& pipeline() {
  static const std::string text = [] {
    const std::string path = std::string(FUSEGRAPH_SOURCE_DIR) + "/configs/orientation.yaml";
    std::ifstream in(path);
    std::string t{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    if (t.empty()) {
      std::fprintf(stderr, "fuzz: cannot read %s\n", path.c_str());
      std::abort();
    }
    return t;
  }();
  return text;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using fusegraph::fuzz::Sandbox;
  if (size == 0) return 0;
  const std::size_t buffer = std::size_t{64} << (data[0] % 8);
  const bool gzip = size >= 3 && data[1] == 0x1f && data[2] == 0x8b;
  const std::string path =
      Sandbox::instance().write_input(gzip ? "log.csv.gz" : "log.csv", data + 1, size - 1);
  for (bool skip_bad : {false, true}) {
    const Reading ahead = read(path, buffer, true, skip_bad);
    const Reading inline_read = read(path, buffer, false, skip_bad);
    if (!(ahead == inline_read)) {
      std::fprintf(stderr,
                   "fuzz: CsvReader with and without read-ahead disagree (skip_bad_rows %d): "
                   "%zu / %zu rows, errors \"%s\" / \"%s\"\n",
                   skip_bad, ahead.lines.size(), inline_read.lines.size(), ahead.error.c_str(),
                   inline_read.error.c_str());
      std::abort();
    }
    if (skip_bad && ahead.error.empty() &&
        static_cast<std::int64_t>(ahead.lines.size()) + ahead.skipped > std::int64_t(size)) {
      std::fprintf(stderr, "fuzz: more rows than bytes\n");
      std::abort();
    }
  }
  fusegraph::ConfigPtr root = fusegraph::parse_yaml(pipeline(), "orientation.yaml");
  fusegraph::apply_overrides(
      root, {"imu.path=" + std::string(gzip ? "log.csv.gz" : "log.csv"), "out.path=estimate.csv"});
  fusegraph::fuzz::add_finite_checks(root);
  fusegraph::fuzz::build_and_run(root);
  return 0;
}
