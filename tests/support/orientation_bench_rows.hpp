// The orientation benchmarks' data (attitude_bench, embed_bench): include from bench/ programs
// that link fusegraph::io.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "fusegraph/io/csv.hpp"

namespace fusegraph::test_support {

/// One IMU sample: stamp (s), gyro (rad/s), accel (m/s²).
struct ImuRow {
  double t;
  Eigen::Vector3d gyro, accel;
};

/// The orientation benchmarks' data, loaded once: BROAD trial 07 (fast rotation, with rest at
/// both ends) with its own stamps, or, when ../shared/data is absent, a synthetic swaying body at
/// 200 Hz (the same order of work per sample).
inline const std::vector<ImuRow>& orientation_bench_rows() {
  static const std::vector<ImuRow> data = [] {
    std::vector<ImuRow> rows;
    const std::string path =
        std::string(FUSEGRAPH_SHARED_DATA_DIR) + "/broad/07_undisturbed_fast_rotation_B.csv.gz";
    if (std::filesystem::exists(path)) {
      CsvReader r(path);
      r.select({r.column("t"), r.column("gx"), r.column("gy"), r.column("gz"), r.column("ax"),
                r.column("ay"), r.column("az")});
      while (r.next()) {
        const auto v = r.values();
        rows.push_back({v[0], {v[1], v[2], v[3]}, {v[4], v[5], v[6]}});
      }
      return rows;
    }
    for (int k = 0; k < 40000; ++k) {
      const double t = 0.005 * k;
      const Eigen::Vector3d w(0.5 * std::sin(2.0 * t), 0.4 * std::cos(1.3 * t), 0.1);
      rows.push_back({t, w, Eigen::Vector3d(0.3 * std::sin(5.0 * t), 0.2, 9.81)});
    }
    return rows;
  }();
  return data;
}

}  // namespace fusegraph::test_support
