// What every binding file shares: JSON <-> Python objects (to_dict()/from_dict() go through the formats' own ToJson
// and FromJson, so a dict equals what the command writes), NumPy arrays <-> cv::Mat without copies where the layout
// allows, paths from str or os.PathLike, and the module's exception classes.
#pragma once

#include <optional>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <grasp/core/io_util.h>
#include <grasp/core/json_io.h>

namespace grasp::python {

namespace py = pybind11;

// Raised for the REM network's functions in a module built without it (GRASP_WITH_TORCH=OFF).
class NotBuiltError : public InputError {
 public:
  using InputError::InputError;
};

// JSON value -> dict/list/str/int/float/bool/None, and back (a non-JSON object raises grasp.InputError naming
// `where`).
py::object ToPython(const nlohmann::json& j);
nlohmann::json FromPython(py::handle h, const std::string& where);

// str, bytes or os.PathLike -> path text; None -> "" (an optional path not given).
std::string PathArg(py::handle h);

// A keyword's number checked as the command checks its option (the same range): grasp.InputError
// "name: must be in [0, 1], got 2" otherwise, NaN and infinities included.
void CheckNumber(double v, const NumberRange& r, const std::string& name);

// A NumPy array as a cv::Mat header over its memory when it is C-contiguous and of the type asked for (no copy:
// `keep` holds the array the header points into while it is used), else converted (a copy, of the same values).
// colour: HxWx3 uint8 (BGR, as OpenCV reads it); depth: HxW float32 metres (float64 converted). Any other shape or
// type raises grasp.InputError naming `name` and what it got.
cv::Mat ColourView(py::handle a, const std::string& name, py::object* keep);
cv::Mat DepthView(py::handle a, const std::string& name, py::object* keep);
// A cv::Mat as a NumPy array sharing its memory (the Mat's reference count keeps it alive; no copy). `writeable`
// false for a view of an object's own image (Frame.bgr, SynthScene.depth, ...): writing into it would change the
// object under a call that reads it in another thread.
py::array ToArray(const cv::Mat& m, bool writeable = true);

// The module's exception classes (created once, in module.cc): Error, InputError, NotObservableError, OutputError,
// NotBuiltError; C++ exceptions are translated to them with the same message.
void RegisterErrors(py::module_& m);

// Runs `f` with the GIL released (detection, refinement and solves); exceptions pass through.
template <typename F>
auto WithoutGil(F&& f) {
  py::gil_scoped_release release;
  return f();
}

// Forwards lines said during a call to Python's logging ("grasp" logger, INFO), after the call (with the GIL).
void LogNotes(const std::vector<std::string>& notes);

}  // namespace grasp::python
