// What every binding file shares: JSON <-> Python objects (to_dict()/from_dict() go through the formats' own ToJson
// and FromJson, so a dict equals what the command writes), NumPy arrays <-> cv::Mat without copies where the layout
// allows, paths from str or os.PathLike, and the module's exception classes.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <grasp/core/camera_file.h>
#include <grasp/core/io_util.h>
#include <grasp/core/json_io.h>
#include <grasp/detect/dataset.h>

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

// What a call says on the way (a line of the command's stderr).
using Note = std::function<void(const std::string&)>;

// Runs f(note) with the GIL released, `note` collecting the lines said on the way, and logs them after (LogNotes).
template <typename F>
auto WithoutGilLogging(F&& f) {
  std::vector<std::string> notes;
  const Note note = [&notes](const std::string& s) { notes.push_back(s); };
  auto out = WithoutGil([&] { return f(note); });
  LogNotes(notes);
  return out;
}

// A dataset read as the command reads it, each of its warnings (skipped label rows, ...) said through `note` as the
// command prints them ("warning: FILE:LINE: ...").
std::function<Dataset(const std::filesystem::path&)> DatasetLoader(const Note& note);

// Entry i of a list the Python way (negative: from the end); IndexError "`what` index out of range" outside.
template <typename T>
const T& Item(const std::vector<T>& v, py::ssize_t i, const char* what) {
  const py::ssize_t n = static_cast<py::ssize_t>(v.size());
  if (i < 0) i += n;
  if (i < 0 || i >= n) throw py::index_error(std::string(what) + " index out of range");
  return v[static_cast<size_t>(i)];
}

// A frame's arrays against each other and its camera: InputError "depth: its size differs from bgr's" (bgr given)
// or "depth: WxH but the camera is WxH" (camera given).
void CheckFrameSizes(const cv::Mat* bgr, const cv::Mat& depth, const CameraFile* camera);

}  // namespace grasp::python
