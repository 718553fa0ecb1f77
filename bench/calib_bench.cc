// Calibration speed (DESIGN "Performance": one hour of 200 Hz data < 2 s), and batch throughput
// in logs per second with 2 workers. Data: the synthetic generator of the calibration tests.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <thread>

#include "calib_synthetic.hpp"
#include "fusegraph/calibration/job.hpp"
#include "fusegraph/io/csv.hpp"

namespace {

synthetic::Truth hour_truth() {
  synthetic::Truth t = synthetic::triad_truth();
  t.hold_s = 98.0;  // 30 s + 3 temperatures × 12 poses × (98 + 1.5) s ≈ 1 h at 200 Hz
  return t;
}

void BM_CalibrateOneHour200Hz(benchmark::State& state) {
  const synthetic::Truth truth = hour_truth();
  const auto log = synthetic::generate(truth);
  const auto options = synthetic::options_for(truth);
  for (auto _ : state) {
    auto report = fusegraph::calib::calibrate_imu(log, options);
    benchmark::DoNotOptimize(report);
  }
  state.counters["samples"] = static_cast<double>(log.size());
  state.counters["ns_per_sample"] = benchmark::Counter(
      static_cast<double>(log.size()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_CalibrateOneHour200Hz)->Unit(benchmark::kMillisecond)->UseRealTime();

// A batch of 8 typical sessions (30 s rest + 36 poses, ≈ 190 s at 200 Hz each) written as CSV,
// calibrated by run_calibration_job (CSV load + calibration + YAML write) on 2 workers.
void BM_BatchLogsPerSecond(benchmark::State& state) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "fusegraph_calib_bench";
  fs::create_directories(dir / "logs");
  const synthetic::Truth truth = synthetic::triad_truth();
  fusegraph::calib::CalibrationJob job;
  job.output = (dir / "out").string();
  job.columns.accel = {"a0", "a1", "a2"};
  job.columns.gyro = {"w0", "w1", "w2"};
  job.columns.temperature = "temp";
  job.columns.time = "t";
  job.options = synthetic::options_for(truth);
  const int logs = 8;
  for (int k = 0; k < logs; ++k) {
    synthetic::Truth t = truth;
    t.seed = 100 + static_cast<unsigned>(k);
    const auto log = synthetic::generate(t);
    const std::string path = (dir / "logs" / ("imu" + std::to_string(k) + ".csv")).string();
    fusegraph::CsvWriter out(path, {"t", "a0", "a1", "a2", "w0", "w1", "w2", "temp"});
    for (std::size_t i = 0; i < log.size(); ++i) {
      const double row[8] = {log.time[i],    log.accel[0][i], log.accel[1][i], log.accel[2][i],
                             log.gyro[0][i], log.gyro[1][i],  log.gyro[2][i],  log.temperature[i]};
      out.write_row(row);
    }
    out.commit();
    job.logs.push_back(path);
  }
  const int workers = static_cast<int>(state.range(0));
  for (auto _ : state) {
    const auto outcomes = fusegraph::calib::run_calibration_job(job, workers, false);
    for (const auto& o : outcomes)
      if (!o.ok()) state.SkipWithError(o.error.c_str());
  }
  state.counters["logs_per_s"] =
      benchmark::Counter(static_cast<double>(logs), benchmark::Counter::kIsIterationInvariantRate);
  fs::remove_all(dir);
}
BENCHMARK(BM_BatchLogsPerSecond)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
