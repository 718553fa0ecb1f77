// ns per embedded step (fusegraph::Pipeline, fusegraph/pipeline.hpp): the host sets gyro and
// accel, steps, and reads the quaternion, one sample per iteration, one core, data in memory.
// The pipeline is configs/orientation.yaml as shipped with its csv_source replaced by an `input`
// node and its csv_sink dropped (the rewrite below), so the figure follows the shipped config.
// Data: BROAD trial 07 (fast rotation, rest at both ends) replayed with its own stamps, looped
// with time continuing; a synthetic walk when ../shared/data is absent.
//   BM_EmbeddedStep     configs/orientation.yaml (gravity_monitor + attitude_filter)
//   BM_EmbeddedInputs   the input node alone (no filter): what the embedding itself costs
// Compare with attitude_bench's BM_OrientationGraph (the same graph fed by a source node).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "fusegraph/pipeline.hpp"
#include "fusegraph_bench_support.hpp"
#include "orientation_bench_rows.hpp"

namespace {

using namespace fusegraph;

using Row = test_support::ImuRow;

const std::vector<Row>& rows() { return test_support::orientation_bench_rows(); }

// configs/orientation.yaml with `imu` an input node and the sink `out` removed.
ConfigPtr embedded_orientation_config() {
  ConfigPtr root = load_yaml_file(std::string(FUSEGRAPH_SOURCE_DIR) + "/configs/orientation.yaml");
  ConfigPtr nodes = root->get("nodes");
  nodes->set("imu", parse_yaml("{type: input, params: {outputs: {gyro: {type: vector3}, "
                               "accel: {type: vector3}}}}",
                               "embed_bench"));
  std::erase_if(nodes->map, [](const auto& entry) { return entry.first == "out"; });
  std::erase_if(root->get("connections")->items,
                [](const ConfigPtr& c) { return c->scalar.find("-> out.") != std::string::npos; });
  return root;
}

void run_steps(benchmark::State& state, Pipeline& p, const char* output) {
  Pipeline::Input gyro = p.input("imu.gyro");
  Pipeline::Input accel = p.input("imu.accel");
  Pipeline::Output out = p.output(output);
  p.start();
  const auto& d = rows();
  const double span = d.back().t - d.front().t + (d[1].t - d[0].t);
  std::size_t k = 0;
  double offset = 0.0;
  for (auto _ : state) {
    const Row& r = d[k];
    const double t = r.t + offset;
    gyro.set(r.gyro, t);
    accel.set(r.accel, t);
    p.step(t);
    benchmark::DoNotOptimize(out[0]);
    if (++k == d.size()) {
      k = 0;
      offset += span;
    }
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["ns_per_step"] =
      benchmark::Counter(static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_EmbeddedStep(benchmark::State& state) {
  Pipeline p = Pipeline::from_config(embedded_orientation_config(), "configs/orientation.yaml",
                                     std::string(FUSEGRAPH_SOURCE_DIR) + "/configs",
                                     test_support::static_graph_options());
  run_steps(state, p, "attitude.quaternion");
}
BENCHMARK(BM_EmbeddedStep);

void BM_EmbeddedInputs(benchmark::State& state) {
  Pipeline p = Pipeline::from_yaml(
      "nodes:\n  imu: {type: input, params: {outputs: {gyro: {type: vector3}, "
      "accel: {type: vector3}}}}\n",
      "inputs.yaml", ".", test_support::static_graph_options());
  run_steps(state, p, "imu.accel");
}
BENCHMARK(BM_EmbeddedInputs);

}  // namespace

BENCHMARK_MAIN();
