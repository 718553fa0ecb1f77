// Fault injection in the simulator (framework/simulate faults.hpp, issue 13 item 3): each fault
// type does to the reported samples exactly what its documentation says, against the clean
// samples of the same scenario and seed; the truth is never touched; bad `faults:` entries are
// errors naming file, line and key.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "fusegraph/io/csv.hpp"
#include "sim_test_util.hpp"

namespace fusegraph::sim {
namespace {

using testing::TempDir;

constexpr double kRate = 100.0;

// The clean reported samples of a short walk (triad: gyro rad/s, accel m/s²), and the same
// samples after an injector built from `specs`.
struct Faulted {
  std::vector<FaultRow> clean, faulted;
  std::vector<unsigned> mask;
};

Faulted inject(const std::vector<FaultSpec>& specs, double duration = 20.0) {
  WalkingMotionConfig walk;
  walk.duration = duration;
  const WalkingTrajectory trajectory(walk, 3);
  ImuErrorConfig errors;
  errors.sample_rate = kRate;
  const ChannelModel triad = ChannelModel::triad();
  ImuSynthesizer imu(trajectory, errors, triad, 3);
  FaultInjector faults(specs, triad, kRate, 3);
  Faulted out;
  ImuSample s;
  while (imu.next(s)) {
    FaultRow r;
    r.stamp = s.t;
    r.gyro = s.gyro_raw;
    r.accel = s.accel_raw;
    out.clean.push_back(r);
    out.mask.push_back(faults.apply(s.index, r));
    out.faulted.push_back(r);
  }
  return out;
}

FaultSpec at(FaultType type, double start, double duration) {
  FaultSpec f;
  f.type = type;
  f.start = start;
  f.duration = duration;
  return f;
}

bool same(const FaultRow& a, const FaultRow& b) {
  return a.stamp == b.stamp && a.gyro == b.gyro && a.accel == b.accel;
}

// Samples [first, last] carry the fault's bit and differ as `check` says; all others are clean.
template <typename Check>
void expect_window(const Faulted& f, FaultType type, int first, int last, Check check) {
  for (std::size_t k = 0; k < f.clean.size(); ++k) {
    const int i = static_cast<int>(k);
    if (i >= first && i <= last) {
      EXPECT_EQ(f.mask[k], fault_bit(type)) << k;
      check(f.clean[k], f.faulted[k], i);
    } else {
      EXPECT_EQ(f.mask[k], 0u) << k;
      EXPECT_TRUE(same(f.clean[k], f.faulted[k])) << k;
    }
  }
}

TEST(SimFaults, NanBurstOnOneChannelOrTheWholeRow) {
  FaultSpec channel = at(FaultType::kNan, 5.0, 0.5);
  channel.sensors = kFaultGyro;
  channel.axes = {false, true, false};
  expect_window(inject({channel}), FaultType::kNan, 500, 549,
                [](const FaultRow& c, const FaultRow& f, int) {
                  EXPECT_TRUE(std::isnan(f.gyro(1)));
                  EXPECT_EQ(f.gyro(0), c.gyro(0));
                  EXPECT_EQ(f.gyro(2), c.gyro(2));
                  EXPECT_EQ(f.accel, c.accel);
                });
  expect_window(inject({at(FaultType::kNan, 5.0, 0.5)}), FaultType::kNan, 500, 549,
                [](const FaultRow& c, const FaultRow& f, int) {
                  EXPECT_TRUE(f.gyro.array().isNaN().all());
                  EXPECT_TRUE(f.accel.array().isNaN().all());
                  EXPECT_EQ(f.stamp, c.stamp);
                });
}

TEST(SimFaults, DropoutMarksTheMissingRows) {
  const Faulted f = inject({at(FaultType::kDropout, 2.005, 1.0)});  // first sample at 2.01
  expect_window(f, FaultType::kDropout, 201, 300, [](const FaultRow&, const FaultRow&, int) {});
}

TEST(SimFaults, StampJitterHasTheGivenStdAndLeavesReadingsAlone) {
  FaultSpec j = at(FaultType::kStampJitter, 0.0, std::numeric_limits<double>::infinity());
  j.jitter_std = 2e-3;
  const Faulted f = inject({j}, 100.0);
  double sum2 = 0.0, sum = 0.0;
  for (std::size_t k = 0; k < f.clean.size(); ++k) {
    const double e = f.faulted[k].stamp - f.clean[k].stamp;
    sum += e;
    sum2 += e * e;
    EXPECT_EQ(f.faulted[k].gyro, f.clean[k].gyro);
    EXPECT_EQ(f.mask[k], fault_bit(FaultType::kStampJitter));
  }
  const double n = static_cast<double>(f.clean.size());
  EXPECT_NEAR(std::sqrt(sum2 / n), 2e-3, 2e-3 * 0.05);  // 10 000 samples: 1.4 % std error
  EXPECT_NEAR(sum / n, 0.0, 4.0 * 2e-3 / std::sqrt(n));
}

TEST(SimFaults, StampJumpShiftsTheStampsWhileItLasts) {
  for (const double jump : {0.5, -0.3}) {
    FaultSpec s = at(FaultType::kStampJump, 10.0, 2.0);
    s.jump = jump;
    expect_window(inject({s}), FaultType::kStampJump, 1000, 1199,
                  [&](const FaultRow& c, const FaultRow& f, int) {
                    EXPECT_DOUBLE_EQ(f.stamp, c.stamp + jump);
                    EXPECT_EQ(f.gyro, c.gyro);
                  });
    s.duration = std::numeric_limits<double>::infinity();  // a clock step that stays
    const Faulted step = inject({s});
    EXPECT_DOUBLE_EQ(step.faulted.back().stamp, step.clean.back().stamp + jump);
  }
}

TEST(SimFaults, GyroSpikeIsOneSampleByDefault) {
  FaultSpec s = at(FaultType::kGyroSpike, 7.0, 0.0);
  s.sensors = kFaultGyro;
  s.axes = {false, false, true};
  s.magnitude = 1e154;
  expect_window(inject({s}), FaultType::kGyroSpike, 700, 700,
                [](const FaultRow& c, const FaultRow& f, int) {
                  EXPECT_EQ(f.gyro(2), c.gyro(2) + 1e154);
                  EXPECT_EQ(f.gyro.head<2>(), c.gyro.head<2>());
                  EXPECT_EQ(f.accel, c.accel);
                });
}

TEST(SimFaults, SaturationClampsTheAccelerometerAtTheRange) {
  FaultSpec s = at(FaultType::kSaturation, 0.0, std::numeric_limits<double>::infinity());
  s.range = 9.0;  // below 1 g: the vertical axis clips at rest
  const Faulted f = inject({s});
  int clipped = 0;
  for (std::size_t k = 0; k < f.clean.size(); ++k) {
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(f.faulted[k].accel(i), std::clamp(f.clean[k].accel(i), -9.0, 9.0));
      clipped += f.faulted[k].accel(i) != f.clean[k].accel(i);
    }
    EXPECT_EQ(f.faulted[k].gyro, f.clean[k].gyro);
  }
  EXPECT_GT(clipped, 1000);
}

TEST(SimFaults, StuckSensorHoldsTheLastReportedValues) {
  const Faulted f = inject({at(FaultType::kStuck, 4.0, 1.0)});
  expect_window(f, FaultType::kStuck, 400, 499, [&](const FaultRow& c, const FaultRow& r, int) {
    EXPECT_EQ(r.gyro, f.clean[399].gyro);
    EXPECT_EQ(r.accel, f.clean[399].accel);
    EXPECT_EQ(r.stamp, c.stamp);
  });
}

TEST(SimFaults, ImpactAddsAHalfSinePulseAlongItsDirections) {
  FaultSpec s = at(FaultType::kImpact, 3.0, 0.05);
  s.magnitude = 100.0;
  s.gyro_magnitude = 5.0;
  s.direction = Eigen::Vector3d(0.6, 0.0, 0.8);
  s.gyro_direction = Eigen::Vector3d::UnitY();
  expect_window(inject({s}), FaultType::kImpact, 300, 304,
                [](const FaultRow& c, const FaultRow& f, int k) {
                  const double pulse = std::sin(std::numbers::pi * (k / kRate - 3.0) / 0.05);
                  const Eigen::Vector3d da = f.accel - c.accel, dg = f.gyro - c.gyro;
                  EXPECT_NEAR(da(0), 60.0 * pulse, 1e-9);
                  EXPECT_NEAR(da(1), 0.0, 1e-12);
                  EXPECT_NEAR(da(2), 80.0 * pulse, 1e-9);
                  EXPECT_NEAR(dg(1), 5.0 * pulse, 1e-12);
                  EXPECT_NEAR(dg(0), 0.0, 1e-12);
                });
}

TEST(SimFaults, RandomFaultsFollowTheirRate) {
  FaultSpec s;
  s.type = FaultType::kGyroSpike;
  s.rate = 1.0;  // per s: 300 expected over 300 s, Poisson σ ≈ 17
  s.magnitude = 50.0;
  const Faulted f = inject({s}, 300.0);
  int events = 0;
  for (const unsigned m : f.mask) events += m != 0;
  EXPECT_NEAR(events, 300.0, 4.0 * std::sqrt(300.0));
}

TEST(SimFaults, FilesKeepTheTruthAndMapEveryWrittenRowToIt) {
  TempDir clean("faults_clean"), faulty("faults_faulty");
  Scenario s;
  s.name = "walk";
  s.walking.duration = 10.0;  // seed4 layout: faults act in SI and go back to volts
  const SimulationResult rc = simulate_to_files(s, clean.str());
  s.faults = {at(FaultType::kDropout, 2.0, 0.5), at(FaultType::kStuck, 6.0, 0.25)};
  const SimulationResult rf = simulate_to_files(s, faulty.str());
  auto slurp = [](const std::string& p) {
    std::stringstream ss;
    ss << std::ifstream(p).rdbuf();
    return ss.str();
  };
  EXPECT_EQ(slurp(rc.truth_path), slurp(rf.truth_path));
  EXPECT_EQ(rf.samples, 2000);
  EXPECT_EQ(rf.rows_written, 2000 - 100);
  EXPECT_EQ(rf.faulted_rows, 50);
  EXPECT_EQ(rf.fault_events[static_cast<int>(FaultType::kDropout)], 1);
  std::vector<std::vector<double>> clean_rows;
  for (CsvReader r(rc.raw_path); r.next();)
    clean_rows.emplace_back(r.values().begin(), r.values().end());
  ASSERT_EQ(clean_rows.size(), 2000u);
  CsvReader raw(rf.raw_path), map(rf.faults_path);
  std::int64_t rows = 0;
  while (raw.next()) {
    ASSERT_TRUE(map.next());
    const auto sample = static_cast<std::int64_t>(map.values()[map.column("sample")]);
    const auto mask = static_cast<unsigned>(map.values()[map.column("faults")]);
    EXPECT_FALSE(sample >= 400 && sample < 500) << "dropped rows are not written";
    ASSERT_TRUE(sample >= 0 && sample < 2000);
    const std::vector<double>& clean_row = clean_rows[static_cast<std::size_t>(sample)];
    EXPECT_EQ(raw.values()[0], map.values()[map.column("stamp")]);
    if (mask == 0) {  // untouched rows are bit for bit the clean ones
      for (std::size_t c = 0; c < raw.values().size(); ++c) {
        EXPECT_EQ(raw.values()[c], clean_row[c]) << sample;
      }
    } else {
      EXPECT_EQ(mask, fault_bit(FaultType::kStuck));
      EXPECT_TRUE(sample >= 1200 && sample < 1250) << sample;
    }
    ++rows;
  }
  EXPECT_EQ(rows, rf.rows_written);
}

TEST(SimFaults, ShippedFaultyWalkHasEveryType) {
  const Scenario s = load_scenario(testing::source_file("configs/scenarios/faulty_walk.yaml"));
  std::array<int, kFaultTypeCount> count{};
  for (const FaultSpec& f : s.faults) {
    ++count[static_cast<std::size_t>(f.type)];
    EXPECT_TRUE(f.random() || f.start < s.walking.duration);
  }
  for (int t = 0; t < kFaultTypeCount; ++t) {
    EXPECT_GT(count[static_cast<std::size_t>(t)], 0) << fault_type_name(static_cast<FaultType>(t));
  }
  EXPECT_EQ(s.channels.layout, "triad");  // what configs/orientation.yaml reads
}

TEST(SimFaults, BadFaultEntriesNameFileLineAndKey) {
  TempDir dir("faults_bad");
  const std::string path = dir.file("bad.yaml");
  const auto expect_error = [&](const std::string& entry, const std::string& key,
                                const std::string& words) {
    std::ofstream(path) << "scenario: walking\nduration: 30\nfaults:\n  - " << entry << "\n";
    try {
      load_scenario(path);
      ADD_FAILURE() << entry << ": accepted";
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("bad.yaml:4:"), std::string::npos) << what;
      EXPECT_NE(what.find("faults[0]." + key), std::string::npos) << what;
      EXPECT_NE(what.find(words), std::string::npos) << what;
    }
  };
  expect_error("{type: nann, start: 1}", "type", "unknown fault type 'nann'");
  expect_error("{type: nan, start: 1, rate: 2}", "rate", "not both");
  expect_error("{type: dropout}", "type", "needs a start");
  expect_error("{type: nan, start: 1, range: 3}", "range", "unknown parameter");
  expect_error("{type: stuck, start: 40}", "start", "after the end of the run");
  expect_error("{type: saturation, rate: 0.1}", "rate", "finite duration");
  expect_error("{type: stamp_jump, start: 1, jump: 0}", "jump", "non-zero");
  expect_error("{type: impact, start: 1, duration: 0}", "duration", "duration > 0");
  expect_error("{type: nan, start: 1, sensor: magnetometer}", "sensor", "magnetometer");
  expect_error("{type: nan, start: -1}", "start", "");
  std::ofstream(path) << "scenario: walking\nduration: 30\nfaults:\n"
                         "  - {type: gyro_spike, start: 3, magnitude: 1.0e154, axis: z}\n"
                         "  - {type: saturation, range: 12}\n";
  const Scenario s = load_scenario(path);
  ASSERT_EQ(s.faults.size(), 2u);
  EXPECT_EQ(s.faults[0].magnitude, 1e154);
  EXPECT_EQ(s.faults[0].axes, (std::array<bool, 3>{false, false, true}));
  EXPECT_EQ(s.faults[1].start, 0.0);  // from the start, to the end by default
  EXPECT_TRUE(std::isinf(s.faults[1].duration));
  EXPECT_EQ(s.faults[1].range, 12.0);
}

}  // namespace
}  // namespace fusegraph::sim
