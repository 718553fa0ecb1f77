// fusegraph.Pipeline: fusegraph::Pipeline (fusegraph/pipeline.hpp) stepped from Python, sample by
// sample or over whole arrays (run_arrays, one GIL release for the loop).
#include "fusegraph/pipeline.hpp"

#include <filesystem>
#include <limits>
#include <map>
#include <optional>

#include "binding.hpp"

namespace fusegraph::python {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;

class PyPipeline {
 public:
  PyPipeline(const std::string& config, const std::vector<std::string>& overrides) {
    GraphOptions options;
    options.overrides = overrides;
    py::gil_scoped_release release;
    // A path to a file, else YAML text (which has a newline or a '{').
    const bool text = config.find('\n') != std::string::npos ||
                      (config.find('{') != std::string::npos && !fs::exists(config));
    p_.emplace(text ? Pipeline::from_yaml(config, "<yaml>", fs::current_path().string(), options)
                    : Pipeline::from_file(config, options));
  }

  Pipeline::Input& input(const std::string& name) {
    auto it = inputs_.find(name);
    if (it == inputs_.end()) it = inputs_.emplace(name, p_->input(name)).first;
    return it->second;
  }
  Pipeline::Output& output(const std::string& name) {
    auto it = outputs_.find(name);
    if (it == outputs_.end()) it = outputs_.emplace(name, p_->output(name)).first;
    return it->second;
  }

  void set(const std::string& name, const py::object& values, std::optional<double> stamp) {
    Pipeline::Input& in = input(name);
    if (values.is_none()) {
      in.set_invalid();
      return;
    }
    const Doubles v = Doubles::ensure(values);
    if (!v || v.ndim() > 1) {
      throw py::value_error("input '" + name + "' takes " + std::to_string(in.dim()) +
                            " numbers (a 1-D array or a number)");
    }
    const std::span<const double> span(v.data(), static_cast<std::size_t>(v.size()));
    if (stamp) {
      in.set(span, *stamp);
    } else {
      in.set(span);
    }
  }

  py::object value(const std::string& name) {
    const Pipeline::Output& out = output(name);
    if (!out.valid()) return py::none();
    Doubles a(out.dim());
    std::copy(out.data(), out.data() + out.dim(), a.mutable_data());
    return a;
  }

  bool step(double t) {
    py::gil_scoped_release release;
    return p_->step(t);
  }

  /// Steps once per t[k] with inputs[name][k] (NaN rows: invalid); returns outputs[name][k]
  /// after step k (NaN rows where invalid or where the step was skipped).
  py::dict run_arrays(const py::object& t_given, const py::dict& inputs,
                      const std::vector<std::string>& outputs) {
    const Doubles t = Doubles::ensure(t_given);
    if (!t || t.ndim() != 1) throw py::value_error("run_arrays: t must be a 1-D array of times");
    const auto n = static_cast<std::size_t>(t.shape(0));
    struct In {
      Pipeline::Input* handle;
      Doubles data;
    };
    std::vector<In> ins;
    for (const auto& [key, value] : inputs) {
      const std::string name = py::str(key).cast<std::string>();
      Pipeline::Input& handle = input(name);
      Doubles a = Doubles::ensure(value);
      const auto dim = static_cast<py::ssize_t>(handle.dim());
      const bool shaped =
          a && ((a.ndim() == 2 && a.shape(1) == dim) || (a.ndim() == 1 && dim == 1));
      if (!shaped || static_cast<std::size_t>(a.shape(0)) != n) {
        throw py::value_error(
            "run_arrays: input '" + name + "' must be an array of shape (" + std::to_string(n) +
            ", " + std::to_string(dim) + ")" +
            (a ? ", not " + std::string(py::str(py::object(a.attr("shape")))) : std::string()));
      }
      ins.push_back({&handle, std::move(a)});
    }
    std::vector<Pipeline::Output*> outs;
    std::vector<std::vector<double>> results;
    for (const std::string& name : outputs) {
      outs.push_back(&output(name));
      results.emplace_back(n * static_cast<std::size_t>(outs.back()->dim()), kNaN);
    }
    {
      py::gil_scoped_release release;
      for (std::size_t k = 0; k < n; ++k) {
        for (In& in : ins) {
          const auto dim = static_cast<std::size_t>(in.handle->dim());
          in.handle->set(std::span<const double>(in.data.data() + k * dim, dim));
        }
        if (!p_->step(t.data()[k])) continue;
        for (std::size_t j = 0; j < outs.size(); ++j) {
          const Pipeline::Output& o = *outs[j];
          if (!o.valid()) continue;
          std::copy(o.data(), o.data() + o.dim(),
                    results[j].begin() + static_cast<long>(k) * o.dim());
        }
      }
    }
    py::dict d;
    for (std::size_t j = 0; j < outs.size(); ++j) {
      const auto dim = static_cast<std::size_t>(outs[j]->dim());
      Doubles a({n, dim});
      std::copy(results[j].begin(), results[j].end(), a.mutable_data());
      d[py::str(outputs[j])] = a;
    }
    return d;
  }

  void finish() {
    py::gil_scoped_release release;
    p_->finish();
  }
  void reset() {
    py::gil_scoped_release release;
    p_->reset();
  }
  py::dict summary() const { return summary_dict(p_->summary()); }
  std::vector<std::string> input_names() const { return p_->input_names(); }
  std::string describe() const { return p_->graph().describe(); }

 private:
  std::optional<Pipeline> p_;
  std::map<std::string, Pipeline::Input> inputs_;
  std::map<std::string, Pipeline::Output> outputs_;
};

}  // namespace

void bind_pipeline(py::module_& m) {
  py::class_<PyPipeline>(m, "Pipeline")
      .def(py::init<const std::string&, const std::vector<std::string>&>(),
           py::arg("config_or_yaml_text"), py::arg("overrides") = std::vector<std::string>{})
      .def(
          "input",
          [](PyPipeline& p, const std::string& name) {
            const Pipeline::Input& in = p.input(name);
            return py::make_tuple(name, in.dim());
          },
          py::arg("name"))
      .def(
          "output",
          [](PyPipeline& p, const std::string& name) {
            const Pipeline::Output& out = p.output(name);
            return py::make_tuple(name, out.dim());
          },
          py::arg("name"))
      .def("set", &PyPipeline::set, py::arg("name"), py::arg("values"),
           py::arg("stamp") = py::none())
      .def("step", &PyPipeline::step, py::arg("t"))
      .def("value", &PyPipeline::value, py::arg("name"))
      .def("run_arrays", &PyPipeline::run_arrays, py::arg("t"), py::arg("inputs"),
           py::arg("outputs"))
      .def("finish", &PyPipeline::finish)
      .def("reset", &PyPipeline::reset)
      .def("summary", &PyPipeline::summary)
      .def("input_names", &PyPipeline::input_names)
      .def("describe", &PyPipeline::describe);
}

}  // namespace fusegraph::python
