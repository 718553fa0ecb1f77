// The fixture of the hybrid-filter plugin tests (hybrid_plugins_test.cc, hybrid_imu_model_test.cc):
// a temporary folder, a gait log written as CSV, a sink's file read back, and graphs of the
// csv_source `imu` and YAML built from the static registry.
#pragma once

#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "fusegraph/graph.hpp"
#include "fusegraph/io/csv.hpp"
#include "fusegraph_test_support.hpp"
#include "hybrid_sim.hpp"

namespace fusegraph {

class HybridPlugins : public ::testing::Test {
 protected:
  std::string path(const std::string& name) const { return tmp_.path(name); }

  // t, gx, gy, gz, ax, ay, az (one NaN accel cell every `nan_every` rows, 0 = none).
  std::string write_log(const std::vector<test::GaitSample>& data, int nan_every = 0) const {
    std::string p = path("log.csv");
    std::ofstream f(p);
    f.precision(17);
    f << "t,gx,gy,gz,ax,ay,az\n";
    for (std::size_t k = 0; k < data.size(); ++k) {
      const auto& d = data[k];
      f << d.t << ',' << d.gyro(0) << ',' << d.gyro(1) << ',' << d.gyro(2) << ',' << d.accel(0)
        << ',';
      if (nan_every > 0 && k % nan_every == 5)
        f << "NaN";
      else
        f << d.accel(1);
      f << ',' << d.accel(2) << '\n';
    }
    return p;
  }
  std::vector<std::vector<double>> read(const std::string& p, std::vector<std::string>* header) {
    CsvReadOptions opt;
    opt.allow_empty = true;
    CsvReader r(p, opt);
    *header = r.header();
    std::vector<std::vector<double>> rows;
    while (r.next()) rows.emplace_back(r.values().begin(), r.values().end());
    return rows;
  }
  // Runs the graph of the csv_source `imu` reading `log`, then `nodes_and_connections` (YAML
  // whose sink writes to OUT, replaced by `out`); errors name `file_name`.
  RunSummary run_graph(const std::string& log, const std::string& nodes_and_connections,
                       const std::string& out, const std::string& file_name) const {
    Graph g = Graph::from_yaml(graph_text(log, nodes_and_connections, out), file_name,
                               tmp_.root().string(), test_support::static_graph_options());
    return g.run();
  }
  static std::string graph_text(const std::string& log, const std::string& nodes_and_connections,
                                const std::string& out = "") {
    return "nodes:\n" + test_support::imu_csv_source_yaml(log) +
           test_support::replace_all(nodes_and_connections, "OUT", out);
  }
  test_support::TempDir tmp_{"fusegraph_hybrid"};
};

}  // namespace fusegraph
