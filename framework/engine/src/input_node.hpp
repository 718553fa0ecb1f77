// Private: the `input` node type, a source whose samples come from the host program through
// fusegraph::Pipeline (fusegraph/pipeline.hpp) instead of a file.
//
//   imu:
//     type: input
//     params:
//       outputs:                       # required: one output port per entry
//         gyro:  {type: vector3}       # a port type (scalar, vector3, quaternion, vector<n>, ...)
//         accel: {size: 3}             # or just a size: vector<3> (then it connects only to
//                                      # inputs that take vector<3> or any)
//
// Each step publishes what the host staged since the previous step and then forgets it, so a
// port the host did not set this cycle is valid = false downstream (a missing sample is never
// read as zero or as the last value). A staged value with a non-finite component is delivered
// as valid = false and counted, as csv_source does with an empty or NaN cell. A value staged
// without a stamp takes the step's time.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "fusegraph/node.hpp"
#include "fusegraph/pipeline.hpp"
#include "fusegraph/plugin.hpp"

namespace fusegraph::detail {

/// One output port of an input node and what the host staged for it. Owned by the node; never
/// moves after configure (the host's Pipeline::Input handles point here).
struct InputSlot {
  std::string name;
  PortType type;
  OutputPort<Eigen::Dynamic> port;
  std::vector<double> values;  // sized once, in configure; host.data points here
  HostSample host;
  std::int64_t missing = 0;    // steps without a value
  std::int64_t nonfinite = 0;  // values with a NaN or infinite component
};

class InputNode final : public Source {
 public:
  using Slot = InputSlot;

  void configure(const Params& p, Ports& ports) override;
  void start() override;
  bool advance(double* time) override;
  void step(const Tick& tick) override;
  void reset() override;
  void report(Report& r) const override;

  std::int64_t dropped_by_last_advance() const override { return dropped_; }

  /// The time of the next step, when this node is the clock, and the steps the host skipped
  /// just before it (their time did not increase: Tick::dropped).
  void set_time(double t, std::int64_t dropped) {
    time_ = t;
    dropped_ = dropped;
  }
  /// Set by the Pipeline that drives this node; a plain Graph cannot (nothing would end its run).
  void set_hosted() { hosted_ = true; }
  /// Forgets what the host staged (for a skipped step). `skipped`: count it in the report.
  void discard(bool skipped);
  /// The slot of output `port`, or nullptr.
  Slot* slot(const std::string& port);
  const std::vector<std::unique_ptr<Slot>>& slots() const { return slots_; }

 private:
  void publish(double time);
  std::vector<std::unique_ptr<Slot>> slots_;
  double time_ = 0.0;
  std::int64_t dropped_ = 0;
  std::int64_t skipped_ = 0;
  bool hosted_ = false;
};

/// The manifest that registers `input` (libfusegraph's only built-in node type).
const PluginManifest* input_manifest();

}  // namespace fusegraph::detail
