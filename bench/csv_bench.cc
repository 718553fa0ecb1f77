// CSV throughput: rows per second for 15 numeric columns (DESIGN "Performance": ≥ 1 million
// rows/s on one core), plain and gzip input, and the writer.
//
// The input is generated once per process in the temporary folder: a time column and 14 sensor
// channels. "typical" cells have 6 decimals (what loggers write, 8-10 characters); "full" cells
// are 17-significant-digit round-trip text, the worst case for the number parser. The graph
// benchmarks run the csv_source plugin (linked statically) as a pipeline's clock, alone and into
// a csv_sink: the end-to-end `fusegraph run` cost of reading and writing a log.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "fusegraph/graph.hpp"
#include "fusegraph/io/csv.hpp"

namespace {

constexpr int kColumns = 15;
constexpr int kRows = 200000;

std::vector<std::string> header() {
  std::vector<std::string> h{"t"};
  for (int i = 1; i < kColumns; ++i) h.push_back("c" + std::to_string(i));
  return h;
}

std::vector<double> row(int i, std::mt19937_64& rng, bool full_precision) {
  std::normal_distribution<double> noise(0.0, 2.0);
  std::vector<double> v(kColumns);
  v[0] = i * 0.005;
  for (int c = 1; c < kColumns; ++c) {
    const double x = std::sin(0.01 * i + c) * 9.81 + noise(rng);
    v[c] = full_precision ? x : std::round(x * 1e6) / 1e6;
  }
  return v;
}

/// The generated input file for (full precision, gzip); made on first use, removed at exit.
const std::string& input(bool full_precision, bool gzip) {
  static std::map<std::pair<bool, bool>, std::string> files;
  static struct Cleanup {
    ~Cleanup() {
      for (const auto& [key, path] : files) std::filesystem::remove(path);
    }
  } cleanup;
  auto& path = files[{full_precision, gzip}];
  if (path.empty()) {
    path = (std::filesystem::temp_directory_path() /
            ("fusegraph_csv_bench_" + std::to_string(::getpid()) + (full_precision ? "_full" : "") +
             (gzip ? ".csv.gz" : ".csv")))
               .string();
    std::mt19937_64 rng(1);
    fusegraph::CsvWriter w(path, header());
    for (int i = 0; i < kRows; ++i) w.write_row(row(i, rng, full_precision));
    w.commit();
  }
  return path;
}

void read_file(benchmark::State& state, bool full_precision, bool gzip) {
  const std::string& path = input(full_precision, gzip);
  fusegraph::CsvReadOptions options;
  options.read_ahead = state.range(0) != 0;
  double checksum = 0.0;
  for (auto _ : state) {
    fusegraph::CsvReader r(path, options);
    while (r.next()) checksum += r.value(kColumns - 1);
    benchmark::DoNotOptimize(checksum);
  }
  state.SetItemsProcessed(state.iterations() * kRows);
  state.counters["bytes_per_row"] = static_cast<double>(std::filesystem::file_size(path)) / kRows;
}

void BM_CsvRead15Columns(benchmark::State& s) { read_file(s, false, false); }
void BM_CsvRead15ColumnsGzip(benchmark::State& s) { read_file(s, false, true); }
void BM_CsvRead15ColumnsFullPrecision(benchmark::State& s) { read_file(s, true, false); }

/// A real log: BROAD trial 02 (gzip, 15 columns, 53240 rows at 285.7 Hz).
void BM_CsvReadBroadTrialGzip(benchmark::State& state) {
  const std::string path =
      std::string(FUSEGRAPH_SHARED_DATA_DIR) + "/broad/02_undisturbed_slow_rotation_B.csv.gz";
  if (!std::filesystem::exists(path)) {
    state.SkipWithError(("real data not found: " + path).c_str());
    return;
  }
  fusegraph::CsvReadOptions options;
  options.read_ahead = state.range(0) != 0;
  std::int64_t rows = 0;
  double checksum = 0.0;
  for (auto _ : state) {
    fusegraph::CsvReader r(path, options);
    r.select({r.column("t"), r.column("gx"), r.column("gy"), r.column("gz"), r.column("ax"),
              r.column("ay"), r.column("az")});  // what the BROAD configs read
    while (r.next()) checksum += r.value(4);
    rows += r.rows();
    benchmark::DoNotOptimize(checksum);
  }
  state.SetItemsProcessed(rows);
}

void BM_CsvWrite15Columns(benchmark::State& state) {
  const bool gzip = state.range(0) != 0;
  const std::string path =
      (std::filesystem::temp_directory_path() /
       ("fusegraph_csv_bench_out_" + std::to_string(::getpid()) + (gzip ? ".csv.gz" : ".csv")))
          .string();
  std::mt19937_64 rng(2);
  std::vector<std::vector<double>> rows;
  rows.reserve(1000);
  for (int i = 0; i < 1000; ++i) rows.push_back(row(i, rng, true));
  fusegraph::CsvWriteOptions options;
  options.write_behind = state.range(1) != 0;
  for (auto _ : state) {
    fusegraph::CsvWriter w(path, header(), options);
    for (int i = 0; i < kRows; ++i) w.write_row(rows[i % rows.size()]);
    w.commit();
  }
  std::filesystem::remove(path);
  state.SetItemsProcessed(state.iterations() * kRows);
}

/// csv_source (15 columns into five ports) as the clock of a graph, optionally → csv_sink.
void graph_run(benchmark::State& state, bool with_sink) {
  static fusegraph::Registry registry = [] {
    fusegraph::Registry r;
    r.add_static(fusegraph::detail::local_manifest());
    return r;
  }();
  const std::string out = (std::filesystem::temp_directory_path() /
                           ("fusegraph_csv_bench_graph_" + std::to_string(::getpid()) + ".csv"))
                              .string();
  std::string yaml = R"(nodes:
  src:
    type: csv_source
    params:
      path: )" + input(false, false) +
                     R"(
      outputs:
        gyro: {type: vector3, columns: [c1, c2, c3]}
        accel: {type: vector3, columns: [c4, c5, c6]}
        mag: {type: vector3, columns: [c7, c8, c9]}
        q: {type: quaternion, columns: [c10, c11, c12, c13]}
        temp: {type: scalar, columns: [c14]}
)";
  if (with_sink) {
    yaml += "  out: {type: csv_sink, params: {path: " + out +
            ", inputs: [gyro, accel, mag, q, temp]}}\nconnections:\n";
    for (const char* port : {"gyro", "accel", "mag", "q", "temp"}) {
      yaml += std::string("  - src.") + port + " -> out." + port + "\n";
    }
  }
  fusegraph::GraphOptions options;
  options.registry = &registry;
  options.scan_plugins = false;
  std::int64_t samples = 0;
  for (auto _ : state) {
    fusegraph::Graph g = fusegraph::Graph::from_yaml(yaml, "bench.yaml", ".", options);
    samples += g.run().samples;
  }
  std::filesystem::remove(out);
  state.SetItemsProcessed(samples);
}

void BM_GraphCsvSource(benchmark::State& s) { graph_run(s, false); }
void BM_GraphCsvSourceToSink(benchmark::State& s) { graph_run(s, true); }

}  // namespace

// Wall-clock time (UseRealTime): with read_ahead / write_behind the work is on a second thread.
BENCHMARK(BM_GraphCsvSource)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_GraphCsvSourceToSink)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_CsvRead15Columns)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("read_ahead")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_CsvRead15ColumnsGzip)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("read_ahead")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_CsvRead15ColumnsFullPrecision)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("read_ahead")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_CsvReadBroadTrialGzip)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("read_ahead")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_CsvWrite15Columns)
    ->ArgsProduct({{0, 1}, {0, 1}})
    ->ArgNames({"gzip", "write_behind"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

BENCHMARK_MAIN();
