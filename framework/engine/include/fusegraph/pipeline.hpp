// fusegraph::Pipeline: a pipeline run inside the host's own program, one step per control cycle.
//
// A Pipeline is a Graph (fusegraph/graph.hpp) whose clock is an `input` node: a source whose
// output ports are declared in the YAML and whose values and stamps the host sets before each
// step, in place of a csv_source. Any output port of any node (`node.port`) can be read after
// the step. Plugins are found as for `fusegraph run` (the config's plugin_path,
// $FUSEGRAPH_PLUGIN_PATH, the installed plugin folder); the host links fusegraph::framework only.
// A host that links plugins statically passes its Registry in GraphOptions (`input` is added
// to it).
//
// Worked example: the recommended orientation pipeline (configs/orientation.yaml) with its
// csv_source replaced by host inputs and no sink:
//
//   nodes:
//     imu:      {type: input, params: {outputs: {gyro: {type: vector3}, accel: {type: vector3}}}}
//     monitor:  {type: gravity_monitor}
//     attitude: {type: attitude_filter}
//   connections:
//     - imu.gyro -> monitor.gyro
//     - imu.accel -> monitor.accel
//     - imu.gyro -> attitude.gyro
//     - imu.accel -> attitude.accel
//     - monitor.qri -> attitude.qri
//
//   fusegraph::Pipeline p = fusegraph::Pipeline::from_file("embed.yaml");
//   fusegraph::Pipeline::Input gyro = p.input("imu.gyro");    // resolve names once ...
//   fusegraph::Pipeline::Input accel = p.input("imu.accel");
//   fusegraph::Pipeline::Output q = p.output("attitude.quaternion");
//   while (control_loop_runs) {                                // ... then step without lookups
//     const Sample s = read_imu();
//     gyro.set(s.gyro, s.t);        // or gyro.set_invalid() when the gyro has no new sample
//     accel.set(s.accel, s.t);
//     p.step(s.t);
//     if (q.valid()) use(q.value());  // Eigen::Map<const Eigen::VectorXd>, w x y z
//   }
//   p.finish();                     // commits the outputs of sinks, if the YAML has any
//
// The input node's ports are declared as `name: {type: vector3}` (any port type) or
// `name: {size: n}` (a vector<n>); examples/embed/README.md lists the details.
//
// Invariants:
//   - A step allocates nothing and looks nothing up: input() and output() resolve a name once
//     and return small handles that stay valid as long as the Pipeline (also across a move).
//   - A value is consumed by the step that follows it. An input not set since the last step is
//     valid = false in this step, never zero nor the previous value; so is a value with a NaN or
//     infinite component (counted in summary()). Downstream nodes see invalid as "no sample".
//   - step(t) ticks at time t (s), which must increase from step to step, as a csv_source's
//     rows do (a cycle whose t does not is skipped and counted). A value set without a stamp is
//     stamped t.
//   - Outputs are resolved before the first step (nodes skip computing outputs nobody reads,
//     and that is fixed when the graph starts; one the graph itself reads may come later);
//     input() may be called at any time.
//   - Several input nodes may feed one graph (sensors at different rates): every one is stepped
//     each cycle, and a port the host did not set that cycle is invalid, as above.
//   - The first source of the YAML (the clock) must be an `input` node, and every node must be
//     a streaming one (no offline smoother: it needs the whole recording before it emits).
//   - Configuration errors (from_file, from_yaml) are ConfigError with file, line and key, as in
//     the rest of the engine; an unknown name in input() or output() is a std::invalid_argument
//     naming the config and the known names.
//   - Not thread-safe: one thread sets inputs, steps and reads outputs.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "fusegraph/export.hpp"
#include "fusegraph/graph.hpp"
#include "fusegraph/port.hpp"

namespace fusegraph {

namespace detail {
struct InputSlot;
/// What the host staged for one input port since the last step. Owned by the input node, never
/// moves; public only so that the handles' hot path is inline.
struct HostSample {
  double* data = nullptr;  // dim values
  int dim = 0;
  bool valid = false;
  bool stamped = false;  // false: the step's time is the stamp
  double stamp = 0.0;
};
/// Throws std::invalid_argument: `input` takes `dim` values, not `given`.
[[noreturn]] FUSEGRAPH_API void wrong_input_size(const InputSlot* input, long given);
}  // namespace detail

class FUSEGRAPH_API Pipeline {
 public:
  /// A host input: one output port of an `input` node. Cheap to copy; valid as long as the
  /// Pipeline it came from. A default-constructed one is unusable.
  class FUSEGRAPH_API Input {
   public:
    Input() = default;
    /// The port's name ("gyro" of "imu.gyro").
    const std::string& name() const;
    const PortType& type() const;
    int dim() const { return sample_->dim; }
    /// Stages `dim()` values for the next step, stamped `stamp` (s), or the step's time.
    void set(std::span<const double> v, double stamp) {
      set(v);
      mark(stamp);
    }
    void set(std::span<const double> v) {
      if (static_cast<long>(v.size()) != sample_->dim) {
        detail::wrong_input_size(slot_, static_cast<long>(v.size()));
      }
      std::copy(v.begin(), v.end(), sample_->data);
      mark();
    }
    template <typename Derived>
    void set(const Eigen::DenseBase<Derived>& v, double stamp) {
      set(v);
      mark(stamp);
    }
    template <typename Derived>
    void set(const Eigen::DenseBase<Derived>& v) {
      if (v.size() != sample_->dim) detail::wrong_input_size(slot_, static_cast<long>(v.size()));
      values() = v;
      mark();
    }
    /// No sample this cycle (the default for an input not set since the last step).
    void set_invalid() { sample_->valid = sample_->stamped = false; }
    /// In-place writing: fill values(), then mark() to stage them.
    Eigen::Map<Eigen::VectorXd> values() {
      return Eigen::Map<Eigen::VectorXd>(sample_->data, sample_->dim);
    }
    void mark(double stamp) {
      sample_->valid = sample_->stamped = true;
      sample_->stamp = stamp;
    }
    void mark() {
      sample_->valid = true;
      sample_->stamped = false;
    }

   private:
    friend class Pipeline;
    Input(detail::InputSlot* slot, detail::HostSample* sample) : slot_(slot), sample_(sample) {}
    detail::InputSlot* slot_ = nullptr;
    detail::HostSample* sample_ = nullptr;
  };

  /// A read-only view of one output port (`node.port`) after the last step.
  class FUSEGRAPH_API Output {
   public:
    Output() = default;
    bool valid() const { return value_->valid; }
    double stamp() const { return value_->stamp; }
    int dim() const { return value_->dim; }
    const double* data() const { return value_->data; }
    double operator[](int i) const { return value_->data[i]; }
    Eigen::Map<const Eigen::VectorXd> value() const {
      return Eigen::Map<const Eigen::VectorXd>(value_->data, value_->dim);
    }
    const PortType& type() const { return *type_; }

   private:
    friend class Pipeline;
    Output(const PortValue* value, const PortType* type) : value_(value), type_(type) {}
    const PortValue* value_ = detail::unconnected_value();
    const PortType* type_ = nullptr;
  };

  /// A pipeline from a YAML file; `overrides` are `node.param=value`, as `fusegraph run --set`.
  static Pipeline from_file(const std::string& path, std::vector<std::string> overrides = {});
  static Pipeline from_file(const std::string& path, const GraphOptions& options);
  /// From YAML text; `name` labels errors and relative paths resolve against `base_dir`.
  static Pipeline from_yaml(const std::string& yaml, const std::string& name = "pipeline.yaml",
                            const std::string& base_dir = ".", const GraphOptions& options = {});
  /// From a parsed config (overrides in `options` are applied to it); `name` labels errors.
  static Pipeline from_config(ConfigPtr root, const std::string& name, const std::string& base_dir,
                              const GraphOptions& options = {});
  /// Adds the node types a Pipeline adds to its registry before the plugin scan (`input`), so
  /// that a listing of the registry (`fusegraph plugins`) shows them with the plugins.
  static void add_builtin_types(Registry& registry);

  Pipeline(Pipeline&&) noexcept;
  Pipeline& operator=(Pipeline&&) noexcept;
  ~Pipeline();

  /// `node.port` of an `input` node (or just `node` when it has one port).
  Input input(std::string_view name);
  /// `node.port` of any node's output; before the first step.
  Output output(std::string_view name);
  /// The names input() knows, in file order ("imu.gyro", ...).
  std::vector<std::string> input_names() const;

  /// Starts the nodes (open files, size buffers). The first step() does it if not done.
  void start();
  /// One cycle at time `t` (s): publishes the staged inputs, runs every node once. A `t` that is
  /// not after the previous step's (or not finite) skips the cycle, as csv_source skips such a
  /// row: the staged inputs are dropped, the outputs keep their values, the next step's
  /// Tick::dropped counts it, and step returns false.
  bool step(double t);
  /// Back to the state right after start() (filters re-initialise; staged inputs are dropped).
  void reset();
  /// Once, after the last step: nodes commit their outputs (a csv_sink renames its file).
  void finish();
  /// Steps so far and the nodes' counters (e.g. "imu: gyro missing 3").
  RunSummary summary() const;
  /// The underlying graph (describe(), dot(), node()).
  const Graph& graph() const;

  struct Impl;

 private:
  explicit Pipeline(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace fusegraph
