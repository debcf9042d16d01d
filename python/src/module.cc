// The extension grasp._grasp; python/grasp/__init__.py re-exports it (docs/python.md).
#include <cstdlib>

#include "python/src/bindings.h"
#include "python/src/convert.h"
#include <grasp/core/io_util.h>

PYBIND11_MODULE(_grasp, m) {
  m.doc() = "The grasp toolkit's libraries: detection, refinement, hand-eye calibration, planning, datasets";
  m.attr("__version__") = GRASP_VERSION;
  m.attr("built_with_network") = grasp::python::NetworkBuilt();
  m.attr("source_data_dir") = GRASP_SOURCE_DATA_DIR;
  // As the command does at start-up (core/io_util.h), unless the process chose its own mmap threshold.
  if (!std::getenv("MALLOC_MMAP_THRESHOLD_")) grasp::KeepFreedMemoryInTheHeap();
  grasp::python::RegisterErrors(m);
  grasp::python::BindCore(m);
  grasp::python::BindDetect(m);
  grasp::python::BindRefine(m);
  grasp::python::BindCalibrate(m);
  grasp::python::BindData(m);
  // The no-copy checks of the tests: where the C++ view of an array points (the array's own data when no copy
  // was made).
  namespace py = pybind11;
  m.def("_depth_view_address", [](py::handle a) {
    py::object keep;
    return reinterpret_cast<uintptr_t>(grasp::python::DepthView(a, "depth", &keep).data);
  });
  m.def("_colour_view_address", [](py::handle a) {
    py::object keep;
    return reinterpret_cast<uintptr_t>(grasp::python::ColourView(a, "bgr", &keep).data);
  });
}
