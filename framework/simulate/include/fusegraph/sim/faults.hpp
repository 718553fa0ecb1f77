// Sensor faults injected into the written IMU samples of a simulation (issue 13 item 3), on top
// of the synthetic generator of ALGORITHM §8.1 (its heel strikes and bias jumps are motion and
// sensor model; these are failures of the sensor and its clock, which DESIGN "Time and
// scheduling" says every node must survive: gaps, repeated and backward stamps). The
// ground truth is never touched: a fault changes what the sensor reports (its readings and
// stamps, or whether a row is written at all), not the motion.
//
// A scenario's `faults:` is a list of maps, one per fault (every key, unit and default:
// framework/simulate/README.md "Faults"). Each entry has a `type`, and either a `start` (s, true
// time; one event) or a `rate` (events per second, a Poisson process over the run), a
// `duration` (s) and the type's parameters. An event covers the samples with true time in
// [start, start + duration), and at least the first sample at or after `start`.
//
// The injector works on one sample at a time in SI units, per channel (rad/s, m/s²; a channel
// maps to one body axis, ChannelSet::axis), so it streams: a soak run of 10⁸ samples keeps only
// the events in progress. Order on a row: impact, gyro spike, saturation, stuck, NaN, stamp
// faults, drop-out.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "fusegraph/params.hpp"
#include "fusegraph/sim/imu_synthesizer.hpp"

namespace fusegraph::sim {

enum class FaultType : int {
  kNan = 0,      // readings replaced by NaN
  kDropout,      // rows not written
  kStampJitter,  // stamp += N(0, std²)
  kStampJump,    // stamp += jump while the event lasts (a clock step; < 0: backward)
  kGyroSpike,    // gyro reading += magnitude on the chosen axes
  kSaturation,   // accelerometer readings clamped to ±range
  kStuck,        // readings frozen at the last reported value
  kImpact,       // half-sine pulse of specific force and body rate the motion does not have
};
constexpr int kFaultTypeCount = 8;

/// The scenario name of a fault type ("nan", "dropout", ...), and its bit in a fault mask.
std::string_view fault_type_name(FaultType type);
constexpr unsigned fault_bit(FaultType type) { return 1u << static_cast<int>(type); }

/// Which sensors and body axes a fault touches.
enum FaultSensor : unsigned { kFaultGyro = 1u, kFaultAccel = 2u };

struct FaultSpec {
  FaultType type = FaultType::kNan;
  double start = std::numeric_limits<double>::quiet_NaN();  // s; NaN: random (`rate`)
  double rate = 0.0;                                        // events per s, when random
  double duration = 0.0;                                    // s; +inf: to the end of the run
  unsigned sensors = kFaultGyro | kFaultAccel;
  std::array<bool, 3> axes{true, true, true};                 // body x, y, z
  double magnitude = 0.0;                                     // spike rad/s, impact m/s²
  double gyro_magnitude = 0.0;                                // impact, rad/s
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();       // impact accel, body, unit
  Eigen::Vector3d gyro_direction = Eigen::Vector3d::UnitX();  // impact gyro, body, unit
  double range = 0.0;                                         // saturation, m/s²
  double jitter_std = 0.0;                                    // s
  double jump = 0.0;                                          // s

  bool random() const { return rate > 0.0; }
};

/// Reads `faults:` entries (ConfigError naming file, line and key on a bad one). `run_duration`
/// (s; +inf when unknown) bounds `start`.
std::vector<FaultSpec> parse_faults(const std::vector<Params>& entries, double run_duration);

/// One sample as the sensor reports it: stamp and SI channel readings.
struct FaultRow {
  double stamp = 0.0;
  Eigen::VectorXd gyro, accel;  // one value per channel (rad/s, m/s²)
};

class FaultInjector {
 public:
  /// `channels` gives the body axis of each channel; `seed` the random streams (one per entry:
  /// event times, jitter), so adding an entry leaves the others' events unchanged.
  FaultInjector(std::vector<FaultSpec> specs, const ChannelModel& channels, double sample_rate,
                std::uint64_t seed);

  /// Applies the faults active at sample `index` (true time index / sample_rate) to `row`;
  /// returns the mask of the fault types that touched it (fault_bit). A row whose mask has
  /// fault_bit(kDropout) is not written. Call with consecutive indices from 0.
  unsigned apply(std::int64_t index, FaultRow& row);

  bool empty() const { return specs_.empty(); }
  /// Events started so far, per type.
  std::int64_t events(FaultType type) const { return events_[static_cast<int>(type)]; }
  /// Rows touched so far, per type (dropped rows under kDropout).
  std::int64_t rows(FaultType type) const { return rows_[static_cast<int>(type)]; }

 private:
  struct Event {
    std::int64_t first = 0, last = 0;       // sample indices, inclusive
    double start = 0.0;                     // s
    Eigen::VectorXd held_gyro, held_accel;  // stuck: the frozen readings
  };
  struct Entry {
    FaultSpec spec;
    std::mt19937_64 rng;
    std::exponential_distribution<double> gap{1.0};
    std::normal_distribution<double> normal{0.0, 1.0};
    double next_start = std::numeric_limits<double>::infinity();  // s
    std::vector<Event> active;
  };
  void open_events(Entry& e, std::int64_t index);
  void apply_entry(Entry& e, const Event& ev, std::int64_t index, FaultRow& row) const;

  std::vector<Entry> entries_;
  std::vector<FaultSpec> specs_;
  std::vector<int> gyro_axis_, accel_axis_;
  double rate_ = 1.0;
  FaultRow last_;  // the last row reported (stuck holds it)
  bool have_last_ = false;
  std::array<std::int64_t, kFaultTypeCount> events_{}, rows_{};
};

}  // namespace fusegraph::sim
