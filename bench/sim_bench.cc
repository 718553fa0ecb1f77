// Simulator and evaluation throughput (framework/simulate, framework/evaluate).
#include <benchmark/benchmark.h>

#include <random>

#include "fusegraph/eval/metrics.hpp"
#include "fusegraph/sim/scenario.hpp"

namespace {

using namespace fusegraph;

// One sample of the walking scenario (truth + seed 4-channel readings), in memory.
void BM_SimulateWalkingSample(benchmark::State& state) {
  sim::Scenario s;
  s.walking.duration = 1e6;
  s.walking.heel_strike = true;
  s.errors.bias_jump_rate = 0.05;
  const auto traj = sim::make_trajectory(s);
  sim::ImuSynthesizer imu(*traj, s.errors, s.channels, 1);
  sim::ImuSample x;
  for (auto _ : state) {
    imu.next(x);
    benchmark::DoNotOptimize(x.accel_raw.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SimulateWalkingSample);

// One sample of the BROAD metric plus Euler errors.
void BM_OrientationErrorSample(benchmark::State& state) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> n;
  std::vector<Eigen::Quaterniond> q(1024);
  for (auto& v : q) v = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
  eval::OrientationErrors errors;
  std::size_t i = 0;
  for (auto _ : state) {
    errors.add(q[i & 1023], q[(i + 1) & 1023]);
    ++i;
  }
  benchmark::DoNotOptimize(errors.inclination.rms());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_OrientationErrorSample);

}  // namespace

BENCHMARK_MAIN();
