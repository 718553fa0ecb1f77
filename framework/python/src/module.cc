// fusegraph._core: the C++ side of the Python package `fusegraph` (framework/python/README.md).
#include "binding.hpp"
#include "fusegraph/version.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "fusegraph's C++ framework (pipelines, compare, calibrate); use the package fusegraph";
  m.attr("__version__") = FUSEGRAPH_VERSION;
  fusegraph::python::bind_errors(m);
  fusegraph::python::bind_pipeline(m);
  fusegraph::python::bind_run(m);
  fusegraph::python::bind_compare(m);
  fusegraph::python::bind_calibrate(m);
  fusegraph::python::bind_plugins(m);
}
