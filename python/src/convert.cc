#include "python/src/convert.h"

#include <cmath>

#include <pybind11/stl.h>

#include <grasp/core/text.h>

namespace grasp::python {

py::object ToPython(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null:
      return py::none();
    case nlohmann::json::value_t::boolean:
      return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer:
      return py::int_(j.get<int64_t>());
    case nlohmann::json::value_t::number_unsigned:
      return py::int_(j.get<uint64_t>());
    case nlohmann::json::value_t::number_float:
      return py::float_(j.get<double>());
    case nlohmann::json::value_t::string:
      return py::str(j.get_ref<const std::string&>());
    case nlohmann::json::value_t::array: {
      py::list l;
      for (const auto& e : j) l.append(ToPython(e));
      return std::move(l);
    }
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (auto it = j.begin(); it != j.end(); ++it) d[py::str(it.key())] = ToPython(it.value());
      return std::move(d);
    }
    default:
      return py::none();
  }
}

nlohmann::json FromPython(py::handle h, const std::string& where) {
  if (h.is_none()) return nullptr;
  if (py::isinstance<py::bool_>(h)) return h.cast<bool>();
  if (py::isinstance<py::int_>(h)) {
    try {
      return h.cast<int64_t>();
    } catch (const py::cast_error&) {
      throw InputError(where + ": an integer out of range");
    }
  }
  if (py::isinstance<py::float_>(h)) return h.cast<double>();
  if (py::isinstance<py::str>(h)) return h.cast<std::string>();
  if (py::isinstance<py::dict>(h)) {
    nlohmann::json j = nlohmann::json::object();
    for (auto kv : h.cast<py::dict>()) {
      if (!py::isinstance<py::str>(kv.first)) throw InputError(where + ": a key that is not text");
      const std::string k = kv.first.cast<std::string>();
      j[k] = FromPython(kv.second, where + "." + k);
    }
    return j;
  }
  if (py::isinstance<py::list>(h) || py::isinstance<py::tuple>(h) || py::isinstance<py::array>(h)) {
    nlohmann::json j = nlohmann::json::array();
    size_t i = 0;
    for (auto e : py::reinterpret_borrow<py::iterable>(h))
      j.push_back(FromPython(e, where + "[" + std::to_string(i++) + "]"));
    return j;
  }
  // NumPy scalars and anything else with __float__/__int__ (np.float64 is a float already).
  if (py::hasattr(h, "item")) return FromPython(h.attr("item")(), where);
  throw InputError(where + ": " + std::string(py::str(py::type::of(h).attr("__name__"))) + " is not JSON");
}

std::string PathArg(py::handle h) {
  if (h.is_none()) return {};
  const py::module_ os = py::module_::import("os");
  return py::str(os.attr("fsdecode")(os.attr("fspath")(h)));
}

void CheckNumber(double v, const NumberRange& r, const std::string& name) {
  if (!std::isfinite(v) || !r.Contains(v))
    throw InputError(name + ": must be " + r.Describe() + ", got " + ShortNumber(v));
}

namespace {

std::string Describe(const py::array& a) {
  std::string shape;
  for (py::ssize_t i = 0; i < a.ndim(); ++i) shape += (i ? "x" : "") + std::to_string(a.shape(i));
  return std::string(py::str(a.dtype())) + " array of shape " + (shape.empty() ? "()" : shape);
}

template <typename T>
cv::Mat View(py::handle h, const std::string& name, int channels, int cv_type, py::object* keep,
             const std::string& want) {
  if (!py::isinstance<py::array>(h)) throw InputError(name + ": expected " + want + " (a NumPy array)");
  const py::array a = py::reinterpret_borrow<py::array>(h);
  const bool shape_ok = channels == 1 ? a.ndim() == 2 : a.ndim() == 3 && a.shape(2) == channels;
  if (!shape_ok || a.shape(0) < 1 || a.shape(1) < 1)
    throw InputError(name + ": expected " + want + ", got " + Describe(a));
  const bool numeric = a.dtype().kind() == 'f' || a.dtype().kind() == 'u' || a.dtype().kind() == 'i';
  if (!numeric) throw InputError(name + ": expected " + want + ", got " + Describe(a));
  // Depth in stored units (uint16 millimetres, say) read as metres would be 1000 times off: refuse it.
  if (channels == 1 && a.dtype().kind() != 'f')
    throw InputError(name + ": expected " + want + ", got " + Describe(a) +
                     " (depth in stored units: read it with grasp.read_depth and its camera file, or convert to "
                     "metres)");
  if (channels == 3 && !a.dtype().is(py::dtype::of<uint8_t>()))
    throw InputError(name + ": expected " + want + ", got " + Describe(a));
  // No copy when the layout allows it; otherwise a C-contiguous array of T with the same values.
  const auto arr = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!arr) throw InputError(name + ": cannot read " + Describe(a) + " as " + want);
  *keep = arr;
  return cv::Mat(static_cast<int>(arr.shape(0)), static_cast<int>(arr.shape(1)), cv_type, const_cast<T*>(arr.data()));
}

}  // namespace

cv::Mat ColourView(py::handle a, const std::string& name, py::object* keep) {
  return View<uint8_t>(a, name, 3, CV_8UC3, keep, "an HxWx3 uint8 colour image (BGR)");
}

cv::Mat DepthView(py::handle a, const std::string& name, py::object* keep) {
  return View<float>(a, name, 1, CV_32F, keep, "an HxW float32 depth image in metres");
}

py::array ToArray(const cv::Mat& m, bool writeable) {
  if (m.empty()) return py::array_t<uint8_t>(std::vector<py::ssize_t>{0, 0});
  cv::Mat* owned = new cv::Mat(m.isContinuous() ? m : m.clone());
  py::capsule base(owned, [](void* p) { delete static_cast<cv::Mat*>(p); });
  py::dtype dt;
  switch (owned->depth()) {
    case CV_8U:
      dt = py::dtype::of<uint8_t>();
      break;
    case CV_16U:
      dt = py::dtype::of<uint16_t>();
      break;
    case CV_32S:
      dt = py::dtype::of<int32_t>();
      break;
    case CV_32F:
      dt = py::dtype::of<float>();
      break;
    case CV_64F:
      dt = py::dtype::of<double>();
      break;
    default:
      throw InputError("internal: an image of OpenCV type " + std::to_string(owned->type()));
  }
  std::vector<py::ssize_t> shape = {owned->rows, owned->cols};
  if (owned->channels() > 1) shape.push_back(owned->channels());
  std::vector<py::ssize_t> strides = {static_cast<py::ssize_t>(owned->step[0]),
                                      static_cast<py::ssize_t>(owned->elemSize())};
  if (owned->channels() > 1) strides.push_back(static_cast<py::ssize_t>(owned->elemSize1()));
  py::array a(dt, shape, strides, owned->data, base);
  if (!writeable) a.attr("flags").attr("writeable") = false;
  return a;
}

namespace {
PyObject *g_error, *g_input, *g_not_observable, *g_output, *g_not_built;

PyObject* NewError(py::module_& m, const char* name, const char* doc, py::tuple bases) {
  const std::string full = std::string("grasp.") + name;
  PyObject* e = PyErr_NewExceptionWithDoc(full.c_str(), doc, bases.ptr(), nullptr);
  if (!e) throw py::error_already_set();
  m.add_object(name, py::handle(e));
  return e;
}
}  // namespace

void RegisterErrors(py::module_& m) {
  g_error = NewError(m, "Error", "Every error of the grasp toolkit.", py::make_tuple(py::handle(PyExc_Exception)));
  g_input =
      NewError(m, "InputError", "Bad input: the message names the file, line or parameter (a command exits 2 for it).",
               py::make_tuple(py::handle(g_error), py::handle(PyExc_ValueError)));
  g_not_observable =
      NewError(m, "NotObservableError",
               "The data does not determine what was asked (a hand-eye recording that leaves a direction "
               "unobservable); the message names the directions and what to record next.",
               py::make_tuple(py::handle(g_input)));
  g_output = NewError(m, "OutputError",
                      "An output could not be written (the path and the system's reason in the message); nothing "
                      "half-written is left.",
                      py::make_tuple(py::handle(g_error), py::handle(PyExc_OSError)));
  g_not_built =
      NewError(m, "NotBuiltError", "A function of the REM network in a module built without it (GRASP_WITH_TORCH=OFF).",
               py::make_tuple(py::handle(g_input), py::handle(PyExc_NotImplementedError)));
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const NotBuiltError& e) {
      PyErr_SetString(g_not_built, e.what());
    } catch (const NotObservableError& e) {
      PyErr_SetString(g_not_observable, e.what());
    } catch (const InputError& e) {
      PyErr_SetString(g_input, e.what());
    } catch (const OutputError& e) {
      PyErr_SetString(g_output, e.what());
    }
  });
}

std::function<Dataset(const std::filesystem::path&)> DatasetLoader(const Note& note) {
  return [note](const std::filesystem::path& d) {
    Dataset ds = LoadDataset(d);
    for (const auto& w : ds.warnings) note("warning: " + w.ToString());
    return ds;
  };
}

void CheckFrameSizes(const cv::Mat* bgr, const cv::Mat& depth, const CameraFile* camera) {
  if (bgr && bgr->size() != depth.size()) throw InputError("depth: its size differs from bgr's");
  if (camera && (depth.cols != camera->intrinsics.width || depth.rows != camera->intrinsics.height))
    throw InputError("depth: " + std::to_string(depth.cols) + "x" + std::to_string(depth.rows) + " but the camera is " +
                     std::to_string(camera->intrinsics.width) + "x" + std::to_string(camera->intrinsics.height));
}

void LogNotes(const std::vector<std::string>& notes) {
  if (notes.empty()) return;
  py::object log = py::module_::import("logging").attr("getLogger")("grasp");
  for (const std::string& n : notes) log.attr("info")(n);
}

}  // namespace grasp::python
