#include "graph_test_nodes.hpp"

#include "fusegraph/plugin.hpp"

namespace fusegraph::testing {

void Ramp::configure(const Params& p, Ports& ports) {
  n_ = p.integer("n", 10, "number of samples", Check::nonnegative());
  gap_ = p.integer("gap", 0, "every gap-th sample invalid (0: none)", Check::nonnegative());
  dt_ = p.number("dt", 0.01, "sample period", Check::positive(), "s");
  ports.output("y", types::kScalar, y_, "k");
  ports.output("v", types::kVector3, v_, "[k, 2k, 3k]");
}

bool Ramp::advance(double* time) {
  if (k_ >= n_) return false;
  *time = static_cast<double>(k_) * dt_;
  const double k = static_cast<double>(k_);
  if (gap_ > 0 && k_ % gap_ == gap_ - 1) {
    y_.invalidate(*time);
    v_.invalidate(*time);
  } else {
    y_.set(k, *time);
    v_.set(Eigen::Vector3d(k, 2 * k, 3 * k), *time);
  }
  ++k_;
  return true;
}

std::vector<std::string>& Recorder::log() {
  static std::vector<std::string> l;
  return l;
}

void Recorder::configure(const Params&, Ports& ports) {
  ports.input("in", types::kAny, in_, "anything");
}

void Recorder::step(const Tick&) {
  log().push_back(name());
  if (in_.valid()) {
    values.emplace_back(in_.data(), in_.data() + in_.dim());
  } else {
    values.emplace_back();
  }
  stamps.push_back(in_.stamp());
}

FUSEGRAPH_REGISTER_NODE(Ramp, "test_ramp", "test source: y = k");
FUSEGRAPH_REGISTER_NODE(Recorder, "test_recorder", "test sink: records its input");

}  // namespace fusegraph::testing
