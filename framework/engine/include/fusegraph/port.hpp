// Typed ports: how values travel between nodes.
//
// A port type is a name and a fixed dimension (`vector3` is 3 doubles, `quaternion` 4, ...). Two
// ports can be connected when their types have the same name and dimension, or when the input
// accepts `any` type (sinks). Every value carries a timestamp (s) and a `valid` bit: a measurement
// that did not arrive, or that a switch turned off, is `valid = false` (DESIGN "Nodes and ports").
//
// Storage for every output is allocated once by the graph; a node reads its inputs and writes its
// outputs through fixed-size Eigen maps, so a step costs what hand-written code costs.
//
//   class Gain final : public fusegraph::Node {
//     fusegraph::InputPort<1> in_;
//     fusegraph::OutputPort<1> out_;
//     void configure(const Params& p, Ports& ports) override {
//       ports.input("in", fusegraph::types::kScalar, in_, "signal");
//       ports.output("out", fusegraph::types::kScalar, out_, "k * signal");
//     }
//     void step(const Tick&) override {
//       if (in_.valid()) out_.set(k_ * in_.value(), in_.stamp()); else out_.invalidate();
//     }
//   };
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

#include "fusegraph/export.hpp"

namespace fusegraph {

/// A port type: name + fixed dimension; component names label CSV columns and plots.
struct FUSEGRAPH_API PortType {
  std::string name;
  int dim = 0;
  std::vector<std::string> components;  // empty: components are numbered 0..dim-1

  /// The label of component i ("x", "roll", or the index).
  std::string component(int i) const;
  bool operator==(const PortType& o) const { return name == o.name && dim == o.dim; }
  bool is_any() const { return name == "any"; }
};

namespace types {
/// 1: a plain number
FUSEGRAPH_API extern const PortType kScalar;
/// 1: a switch, 0 or 1 (γ switches, QRI)
FUSEGRAPH_API extern const PortType kFlag;
/// 3: x, y, z (rad/s, m/s², ...)
FUSEGRAPH_API extern const PortType kVector3;
/// 3: roll, pitch, yaw (rad), ZYX
FUSEGRAPH_API extern const PortType kEuler;
/// 4: w, x, y, z; unit, sensor→world
FUSEGRAPH_API extern const PortType kQuaternion;
/// 7: gx, gy, gz (rad/s), ax, ay, az (m/s²), temp (°C)
FUSEGRAPH_API extern const PortType kImu;
/// inputs only: adopts the type of whatever is connected
FUSEGRAPH_API extern const PortType kAny;
/// `vector<n>`: n numbers.
FUSEGRAPH_API PortType vector(int n);
/// `covariance<n>`: an n×n matrix, row-major.
FUSEGRAPH_API PortType covariance(int n);
/// Looks up a type by name ("vector3", "covariance<2>", "vector<5>"); dim 0 if unknown.
FUSEGRAPH_API PortType by_name(std::string_view name);
}  // namespace types

/// One port's value as stored by the graph. Allocated once; never moves while a graph runs.
struct PortValue {
  double stamp = 0.0;
  bool valid = false;
  double* data = nullptr;  // `dim` doubles
  int dim = 0;
};

namespace detail {
/// The value an input reads before it is connected: invalid, zero-size.
FUSEGRAPH_API const PortValue* unconnected_value();
/// The graph builder's access to port and node internals (framework/engine/src/graph_impl.hpp).
struct GraphAccess;
}  // namespace detail

/// Base of InputPort<N>; the graph binds it to the upstream output's storage.
class FUSEGRAPH_API InputPortBase {
 public:
  bool valid() const { return value_->valid; }
  double stamp() const { return value_->stamp; }
  int dim() const { return value_->dim; }
  const double* data() const { return value_->data; }
  /// The type actually connected (for `any` inputs, the upstream type).
  const PortType& type() const { return type_; }
  bool connected() const { return value_ != detail::unconnected_value(); }

 protected:
  friend struct detail::GraphAccess;
  const PortValue* value_ = detail::unconnected_value();
  PortType type_;
};

/// An input of fixed dimension N (or Eigen::Dynamic, for sinks and generic filters).
template <int N>
class InputPort : public InputPortBase {
 public:
  using Vector = Eigen::Matrix<double, N, 1>;
  Eigen::Map<const Vector> value() const { return Eigen::Map<const Vector>(value_->data, dim()); }
  /// For N == 1: the value as a number.
  double scalar() const { return value_->data[0]; }
  /// For flags: valid and non-zero.
  bool on() const { return value_->valid && value_->data[0] != 0.0; }
};

/// Base of OutputPort<N>; points at storage the graph owns.
class FUSEGRAPH_API OutputPortBase {
 public:
  bool valid() const { return value_.valid; }
  double stamp() const { return value_.stamp; }
  int dim() const { return value_.dim; }
  void invalidate() { value_.valid = false; }
  void invalidate(double stamp) {
    value_.valid = false;
    value_.stamp = stamp;
  }
  const PortValue& storage() const { return value_; }
  /// True once the graph has connected at least one input to this output (fixed before start()).
  /// A node may skip computing an output that nobody reads.
  bool connected() const { return readers_ > 0; }

 protected:
  friend struct detail::GraphAccess;
  PortValue value_;
  int readers_ = 0;
};

template <int N>
class OutputPort : public OutputPortBase {
 public:
  using Vector = Eigen::Matrix<double, N, 1>;
  /// Writable view of the value; call mark() (or set()) to publish it as valid.
  Eigen::Map<Vector> value() { return Eigen::Map<Vector>(value_.data, value_.dim); }
  template <typename Derived>
  void set(const Eigen::MatrixBase<Derived>& v, double stamp) {
    value() = v;
    mark(stamp);
  }
  void set(double v, double stamp) {
    value_.data[0] = v;
    mark(stamp);
  }
  void mark(double stamp) {
    value_.valid = true;
    value_.stamp = stamp;
  }
};

}  // namespace fusegraph
