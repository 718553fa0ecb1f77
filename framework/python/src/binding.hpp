// The pybind11 extension fusegraph._core (framework/python/README.md): one bind_* per topic.
// Every call into the framework releases the GIL; a fusegraph::ConfigError becomes the Python
// exception fusegraph.ConfigError (a ValueError with file, line, column, key and message).
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "fusegraph/graph.hpp"

namespace fusegraph::python {

namespace py = pybind11;

void bind_errors(py::module_& m);     // errors.cc
void bind_pipeline(py::module_& m);   // pipeline.cc
void bind_run(py::module_& m);        // run.cc
void bind_compare(py::module_& m);    // compare.cc
void bind_calibrate(py::module_& m);  // calibrate.cc
void bind_plugins(py::module_& m);    // plugins.cc

/// A run summary as a dict: samples, seconds, text (RunSummary::to_string()) and reports
/// {node: [(name, count, note), ...]}.
py::dict summary_dict(const RunSummary& summary);

/// A float for a finite value, else None.
py::object number_or_none(double v);

}  // namespace fusegraph::python
