// Each fault of the simulator (faults.hpp) against each shipped orientation pipeline (issue 13
// item 3): no non-finite value in a valid output, the covariance output symmetric positive
// definite, and the error back under max(1°, the clean run's 95th percentile) within 5 s of the
// fault's end (fault_recovery.hpp says exactly how that is scored). The truth is the simulator's.
//
// The recovery table of docs/RESULTS.md is this test's output:
//   build/bin/fault_recovery_test --gtest_filter='*Table*'   (or scripts/fault_recovery_table)
#include "fault_recovery.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <utility>

namespace fusegraph::fault_test {
namespace {

// Every fault starts at 10 s of the 25 s walk; `end` is when the sensor reports sanely again.
const std::vector<Fault>& faults() {
  static const std::vector<Fault> f{
      {"nan_row", "{type: nan, start: 10, duration: 0.5}", 10.0, 10.5},
      {"nan_gyro_x", "{type: nan, start: 10, duration: 0.5, sensor: gyro, axis: x}", 10.0, 10.5},
      {"dropout_1s", "{type: dropout, start: 10, duration: 1}", 10.0, 11.0},
      {"stamp_jitter", "{type: stamp_jitter, start: 10, duration: 3, std: 0.002}", 10.0, 13.0},
      // A clock step that stays: the stamps are regular again right after a forward step; after
      // a backward one the rows are skipped until the stamps pass the last one delivered.
      {"stamp_jump_fwd", "{type: stamp_jump, start: 10, jump: 0.5}", 10.0, 10.0},
      {"stamp_jump_back", "{type: stamp_jump, start: 10, jump: -0.5}", 10.0, 10.5},
      {"gyro_spike_1e154", "{type: gyro_spike, start: 10, magnitude: 1.0e154}", 10.0, 10.01},
      {"gyro_spike_20", "{type: gyro_spike, start: 10, magnitude: 20, axis: all}", 10.0, 10.01},
      {"accel_saturation", "{type: saturation, start: 10, duration: 3, range: 10}", 10.0, 13.0},
      {"stuck_1s", "{type: stuck, start: 10, duration: 1}", 10.0, 11.0},
      {"impact", "{type: impact, start: 10, duration: 0.03, accel_peak: 100, gyro_peak: 5}", 10.0,
       10.03},
  };
  return f;
}

struct Row {
  std::string fault, estimator;
  Recovery rec;
  Run run;
};

std::vector<Row> measure_all() {
  test_support::TempDir dir("fusegraph_fault_recovery");
  std::vector<Row> rows;
  for (const Estimator& e : estimators()) {
    const Run clean = run(dir, e, nullptr);
    EXPECT_EQ(clean.non_finite, 0) << e.name;
    for (const Fault& f : faults()) {
      Row r{f.name, e.name, {}, run(dir, e, &f)};
      r.rec = recovery(r.run, clean, f);
      // FUSEGRAPH_FAULT_TRACE=fault:estimator prints that run's error next to the clean one's.
      const char* trace = std::getenv("FUSEGRAPH_FAULT_TRACE");
      if (trace != nullptr && r.fault + ":" + r.estimator == trace) {
        for (std::size_t k = 0; k < clean.t.size(); k += 10) {
          std::printf("%6.2f %8.3f %8.3f\n", clean.t[k], clean.error[k] / kDeg,
                      r.run.error[k] / kDeg);
        }
      }
      rows.push_back(std::move(r));
    }
  }
  return rows;
}

TEST(FaultRecovery, TableOfEveryFaultAndEstimator) {
  const std::vector<Row> rows = measure_all();
  std::printf(
      "\n| fault | estimator | recovered (≤ 5 s) | time to recover (s) | threshold (°) | max error "
      "to 5 s after (°) | max error 5–10 s after (°) | valid rows | min λ/λmax of P |\n"
      "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |\n");
  for (const Row& r : rows) {
    std::printf("| %s | %s | %s | %.2f | %.2f | %.2f | %.2f | %lld/%lld | %.1e |\n",
                r.fault.c_str(), r.estimator.c_str(), r.rec.recovered() ? "yes" : "**no**",
                r.rec.time, r.rec.threshold / kDeg, r.rec.peak / kDeg, r.rec.after / kDeg,
                static_cast<long long>(r.run.valid), static_cast<long long>(r.run.rows),
                r.run.worst_lambda);
  }
  std::fflush(stdout);
  for (const Row& r : rows) {
    SCOPED_TRACE(r.fault + " × " + r.estimator);
    EXPECT_EQ(r.run.non_finite, 0) << r.run.summary;
    EXPECT_GT(r.run.valid, r.run.rows * 8 / 10);
    EXPECT_GT(r.run.covariances, 0);
    EXPECT_EQ(r.run.bad_covariances, 0) << "worst λ_min/λ_max " << r.run.worst_lambda;
    EXPECT_TRUE(r.rec.recovered())
        << "over the bound " << r.rec.time << " s after the end; " << r.run.summary;
  }
}

}  // namespace
}  // namespace fusegraph::fault_test
