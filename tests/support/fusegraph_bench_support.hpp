// Benchmarks of whole graphs (Google Benchmark; include only from bench/ programs).
#pragma once

#include <benchmark/benchmark.h>

#include <string>

#include "fusegraph_test_support.hpp"

namespace fusegraph::test_support {

/// Times `samples` steps of the graph in `yaml` (built from the static registry) per
/// iteration; building, start() and finish() are not timed. Sets items processed and the
/// counter ns_per_sample.
inline void run_graph_benchmark(benchmark::State& state, const std::string& yaml, long samples) {
  const GraphOptions o = static_graph_options();
  for (auto _ : state) {
    state.PauseTiming();
    Graph g = Graph::from_yaml(yaml, "bench.yaml", ".", o);
    g.start();
    state.ResumeTiming();
    while (g.step()) {
    }
    state.PauseTiming();
    g.finish();
    state.ResumeTiming();
  }
  state.SetItemsProcessed(state.iterations() * samples);
  state.counters["ns_per_sample"] =
      benchmark::Counter(static_cast<double>(state.iterations() * samples),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

}  // namespace fusegraph::test_support
