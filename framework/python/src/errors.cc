// fusegraph.ConfigError: the engine's ConfigError with its location and key kept.
#include "binding.hpp"
#include "fusegraph/config_tree.hpp"

namespace fusegraph::python {

void bind_errors(py::module_& m) {
  static py::exception<ConfigError> config_error(m, "ConfigError", PyExc_ValueError);
  config_error.doc() =
      "A configuration error (a ValueError): `file`, `line`, `column` (0 = unknown), `key` "
      "(e.g. 'nodes.imu.params.path') and `message` (the full text, 'file:line: key: ...').";
  // By value: pybind11's ExceptionTranslator is void (*)(std::exception_ptr).
  // NOLINTNEXTLINE(performance-unnecessary-value-param)
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ConfigError& e) {
      const py::object type = py::reinterpret_borrow<py::object>(config_error.ptr());
      py::object error = type(std::string(e.what()));
      error.attr("file") = e.where().file;
      error.attr("line") = e.where().line;
      error.attr("column") = e.where().column;
      error.attr("key") = e.key();
      error.attr("message") = std::string(e.what());
      PyErr_SetObject(config_error.ptr(), error.ptr());
    }
  });
}

py::object number_or_none(double v) {
  if (!std::isfinite(v)) return py::none();
  return py::float_(v);
}

py::dict summary_dict(const RunSummary& summary) {
  py::dict reports;
  for (const auto& node : summary.reports) {
    py::list lines;
    for (const auto& line : node.report.lines()) {
      lines.append(py::make_tuple(line.name, line.count, line.note));
    }
    reports[py::str(node.node)] = lines;
  }
  py::dict d;
  d["samples"] = summary.samples;
  d["seconds"] = summary.seconds;
  d["text"] = summary.to_string();
  d["reports"] = reports;
  return d;
}

}  // namespace fusegraph::python
