// Helpers of the claim tests (ALGORITHM §8.2): run the pipelines of configs/experiments with
// `fusegraph compare` and read their estimate files and the simulator's truth column by column.
#pragma once

#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "fusegraph/io/csv.hpp"
#include "sim_test_util.hpp"

namespace fusegraph::sim::testing {

/// Whole columns of a (test-sized) CSV file, by name.
class Columns {
 public:
  Columns(const std::string& path, const std::vector<std::string>& names) : names_(names) {
    CsvReader in(path);
    std::vector<int> index;
    index.reserve(names.size());
    for (const std::string& n : names) index.push_back(in.column(n));
    in.select(index);
    data_.resize(names.size());
    while (in.next()) {
      for (std::size_t i = 0; i < names.size(); ++i) data_[i].push_back(in.value(i));
    }
  }
  const std::vector<double>& operator[](const std::string& name) const {
    for (std::size_t i = 0; i < names_.size(); ++i) {
      if (names_[i] == name) return data_[i];
    }
    throw std::out_of_range("column not read: " + name);
  }
  std::size_t rows() const { return data_.empty() ? 0 : data_[0].size(); }

 private:
  std::vector<std::string> names_;
  std::vector<std::vector<double>> data_;
};

/// The `fusegraph compare` command line running configs/experiments/<pipeline>.yaml for each
/// pipeline on each recording, writing into `out` (estimates: estimate_path(out, p, r)).
inline std::string compare_arguments(const std::vector<std::string>& pipelines,
                                     const std::vector<std::string>& recordings,
                                     const std::string& out,
                                     const std::vector<std::string>& sets = {}) {
  std::string a = "compare";
  for (const std::string& p : pipelines)
    a += " " + source_file("configs/experiments/" + p + ".yaml");
  a += " --data";
  for (const std::string& r : recordings) a += " " + r;
  a += " --out " + out + " --jobs 2";
  for (const std::string& s : sets) a += " --set " + s;
  return a;
}

/// A shipped scenario simulated into a folder and `fusegraph compare` run on it.
struct ScenarioComparison {
  SimulationResult sim;
  std::string out;  // compare's output folder: estimate_path(out, pipeline, scenario)
  int exit_status = -1;
};

/// Simulates configs/scenarios/<scenario>.yaml into `dir` and runs compare_arguments(pipelines)
/// on it into dir/out.
inline ScenarioComparison compare_on_shipped_scenario(const TempDir& dir,
                                                      const std::string& scenario,
                                                      const std::vector<std::string>& pipelines) {
  ScenarioComparison c;
  c.sim = simulate_shipped_scenario(scenario, dir.str());
  c.out = dir.file("out");
  c.exit_status = run_fusegraph(compare_arguments(pipelines, {c.sim.raw_path}, c.out));
  return c;
}

/// The estimate file compare writes for a pipeline (config stem) and a recording (file stem).
inline std::string estimate_path(const std::string& out, const std::string& pipeline,
                                 const std::string& recording) {
  return out + "/" + pipeline + "__" + recording + ".csv";
}

/// E_12(θ)·b: the roll and pitch Euler-rate drift a gyro bias b causes (ALGORITHM §1.2, §5.4).
inline std::pair<double, double> euler_rate_drift(double roll, double pitch, double bx, double by,
                                                  double bz) {
  const double t = std::tan(pitch);
  return {bx + std::sin(roll) * t * by + std::cos(roll) * t * bz,
          std::cos(roll) * by - std::sin(roll) * bz};
}

/// The true E_12·b of every row of a simulator truth file.
struct TrueDrift {
  std::vector<double> roll_rate, pitch_rate;
};
inline TrueDrift true_drift(const std::string& truth_path) {
  const Columns t(truth_path, {"roll", "pitch", "bias_x", "bias_y", "bias_z"});
  TrueDrift d;
  for (std::size_t i = 0; i < t.rows(); ++i) {
    const auto [r, p] = euler_rate_drift(t["roll"][i], t["pitch"][i], t["bias_x"][i],
                                         t["bias_y"][i], t["bias_z"][i]);
    d.roll_rate.push_back(r);
    d.pitch_rate.push_back(p);
  }
  return d;
}

/// x̂_d − the true E_12·b of the rows of an estimate (columns drift.0, drift.1) from `from` on,
/// roll and pitch interleaved (the order an RMS over both axes adds them in).
inline std::vector<double> drift_errors(const Columns& estimate, const TrueDrift& truth,
                                        std::size_t from) {
  std::vector<double> errors;
  for (std::size_t i = from; i < estimate.rows(); ++i) {
    errors.push_back(estimate["drift.0"][i] - truth.roll_rate[i]);
    errors.push_back(estimate["drift.1"][i] - truth.pitch_rate[i]);
  }
  return errors;
}

/// Half-open index ranges [begin, end) where `flag(i)` holds, in order.
template <typename Flag>
std::vector<std::pair<std::size_t, std::size_t>> runs_where(std::size_t n, Flag flag) {
  std::vector<std::pair<std::size_t, std::size_t>> runs;
  for (std::size_t i = 0; i < n;) {
    if (!flag(i)) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < n && flag(j)) ++j;
    runs.emplace_back(i, j);
    i = j;
  }
  return runs;
}

/// Least-squares slope of y against x.
inline double fitted_slope(const std::vector<double>& x, const std::vector<double>& y) {
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) mx += x[i], my += y[i];
  mx /= static_cast<double>(x.size());
  my /= static_cast<double>(y.size());
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
  }
  return sxy / sxx;
}

}  // namespace fusegraph::sim::testing
