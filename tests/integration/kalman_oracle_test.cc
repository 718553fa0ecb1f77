// The pykalman_robot oracle (../shared/data/oracles/pykalman_robot, see data/README.md) run as a
// YAML pipeline csv_source → kalman_filter → csv_sink through the `fusegraph run` CLI. The
// pipeline is written at test time from model.yaml (A → Phi, C → H, the offsets b[k] as the input
// with Γ = I and input_timing: previous); nothing from the data folder is copied into the repo.
// Filtered means and covariances must match pykalman's expected.csv to 1e-9, including k = 0
// (x[0|0] = x0: the measurement at k = 0 is missing).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "fusegraph/config_tree.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kOracle = fs::path(FUSEGRAPH_SHARED_DATA_DIR) / "oracles" / "pykalman_robot";

// A parsed YAML value written back as flow YAML, scalars exactly as written in the file.
std::string flow(const fusegraph::ConfigNode& n) {
  using K = fusegraph::ConfigNode::Kind;
  if (n.kind == K::kScalar) return n.scalar;
  if (n.kind == K::kSequence) {
    std::string s = "[";
    for (size_t i = 0; i < n.items.size(); ++i) s += (i ? ", " : "") + flow(*n.items[i]);
    return s + "]";
  }
  throw std::runtime_error("unexpected YAML node in model.yaml");
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::string c;
  std::istringstream ss(line);
  while (std::getline(ss, c, ',')) cells.push_back(c);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

std::map<std::string, std::vector<double>> read_csv(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  const auto header = split(line);
  std::map<std::string, std::vector<double>> cols;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const auto cells = split(line);
    for (size_t i = 0; i < header.size(); ++i)
      cols[header[i]].push_back(i < cells.size() && !cells[i].empty() ? std::stod(cells[i])
                                                                      : std::nan(""));
  }
  return cols;
}

TEST(PykalmanOracle, KalmanFilterPipelineThroughCliReproducesExpected) {
  if (!fs::exists(kOracle / "model.yaml")) {
    GTEST_SKIP() << "oracle data not found at " << kOracle << " (../shared/data is absent)";
  }
  const fs::path dir =
      fs::temp_directory_path() / ("fusegraph_pykalman_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);

  const auto model = fusegraph::load_yaml_file((kOracle / "model.yaml").string());
  auto get = [&](const char* key) {
    const auto v = model->get(key);
    if (!v) throw std::runtime_error(std::string("model.yaml has no ") + key);
    return flow(*v);
  };
  std::ostringstream yaml;
  // The plugins of this build tree first (their folder comes from CMake).
  yaml << "plugin_path: [" << FUSEGRAPH_TEST_PLUGIN_DIR << "]\n"
       << "nodes:\n"
       << "  src:\n    type: csv_source\n    params:\n"
       << "      path: " << (kOracle / "input.csv").string() << "\n"
       << "      time: k\n"
       << "      outputs:\n"
       << "        b: {type: 'vector<5>', columns: [b1, b2, b3, b4, b5]}\n"
       << "        z: {type: 'vector<2>', columns: [z1, z2]}\n"
       << "  kf:\n    type: kalman_filter\n    params:\n"
       << "      Phi: " << get("A") << "\n"
       << "      Gamma: [[1,0,0,0,0],[0,1,0,0,0],[0,0,1,0,0],[0,0,0,1,0],[0,0,0,0,1]]\n"
       << "      input_timing: previous\n"
       << "      H: " << get("C") << "\n"
       << "      d: " << get("d") << "\n"
       << "      Q: " << get("Q") << "\n"
       << "      R: " << get("R") << "\n"
       << "      x0: " << get("x0") << "\n"
       << "      P0: " << get("P0") << "\n"
       << "  out: {type: csv_sink, params: {path: out.csv, inputs: [state, covariance]}}\n"
       << "connections:\n"
       << "  - src.b -> kf.u\n  - src.z -> kf.y\n"
       << "  - kf.state -> out.state\n  - kf.covariance -> out.covariance\n";
  const fs::path config = dir / "pykalman.yaml";
  std::ofstream(config) << yaml.str();

  const std::string cmd = std::string("\"") + FUSEGRAPH_CLI + "\" run \"" + config.string() +
                          "\" > \"" + (dir / "log.txt").string() + "\" 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream log(dir / "log.txt");
  const std::string log_text((std::istreambuf_iterator<char>(log)), {});
  ASSERT_EQ(rc, 0) << "fusegraph run failed:\n" << log_text;

  const auto out = read_csv(dir / "out.csv");
  const auto expected = read_csv(kOracle / "expected.csv");
  const size_t rows = expected.at("k").size();
  ASSERT_EQ(rows, 501u);
  ASSERT_EQ(out.at("state.0").size(), rows);
  double worst = 0.0;
  for (size_t k = 0; k < rows; ++k) {
    for (int i = 0; i < 5; ++i) {
      const double x = out.at("state." + std::to_string(i))[k];
      const double xe = expected.at("x" + std::to_string(i + 1))[k];
      ASSERT_NEAR(x, xe, 1e-9) << "x" << i + 1 << " at k=" << k;
      worst = std::max(worst, std::abs(x - xe));
      for (int j = 0; j < 5; ++j) {
        const double p = out.at("covariance." + std::to_string(i) + std::to_string(j))[k];
        const double pe = expected.at("P" + std::to_string(i + 1) + std::to_string(j + 1))[k];
        ASSERT_NEAR(p, pe, 1e-9) << "P" << i + 1 << j + 1 << " at k=" << k;
        worst = std::max(worst, std::abs(p - pe));
      }
    }
  }
  std::cout << "pykalman oracle: worst absolute difference " << worst << "\n";
  fs::remove_all(dir);
}

}  // namespace
