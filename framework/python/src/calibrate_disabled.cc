// A build without calibration (FUSEGRAPH_BUILD_CALIBRATION=OFF): the calibrate functions say so.
#include "binding.hpp"

namespace fusegraph::python {

void bind_calibrate(py::module_& m) {
  for (const char* name : {"calibration_job", "calibrate_log", "calibrate_report", "calibrate"}) {
    m.def(name, [](const py::args&, const py::kwargs&) {
      throw std::runtime_error(
          "fusegraph was built without calibration "
          "(FUSEGRAPH_BUILD_CALIBRATION=OFF)");
    });
  }
}

}  // namespace fusegraph::python
