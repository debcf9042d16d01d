// grasp.Camera, grasp.Gripper, the image readers and grasp.Frame (a colour + depth pair read as `grasp detect`
// reads it).
#include <pybind11/stl.h>

#include "python/src/bindings.h"
#include "python/src/convert.h"
#include <grasp/core/camera_file_io.h>
#include <grasp/core/gripper_io.h>
#include <grasp/core/image_io.h>
#include <grasp/core/json_io.h>
#include <grasp/core/text.h>
#include <grasp/pipeline/detect_request.h>

namespace grasp::python {

namespace {

CameraFile CameraFromDict(py::handle d) { return CameraFileFromJson(FromPython(d, "camera"), JsonPlace("camera")); }

std::string CameraRepr(const CameraFile& c) {
  const Intrinsics& k = c.intrinsics;
  return "Camera(" + std::to_string(k.width) + "x" + std::to_string(k.height) + ", fx=" + ShortNumber(k.fx) +
         ", fy=" + ShortNumber(k.fy) + ", cx=" + ShortNumber(k.cx) + ", cy=" + ShortNumber(k.cy) + ", depth_kind='" +
         ToString(c.depth_kind) + "', " + ToString(c.source) + ")";
}

}  // namespace

void BindCore(py::module_& m) {
  py::class_<CameraFile>(m, "Camera",
                         "A camera file (docs/cameras.md, grasp-camera/1): the pinhole intrinsics, optional "
                         "distortion, how the depth is scaled and what it measures, calibrated or nominal.")
      .def(py::init([](double fx, double fy, double cx, double cy, int width, int height, const std::string& depth_kind,
                       std::optional<double> depth_scale_m_per_unit, std::optional<std::vector<double>> distortion,
                       const std::string& intrinsics) {
             nlohmann::json j = {{"fx", fx},
                                 {"fy", fy},
                                 {"cx", cx},
                                 {"cy", cy},
                                 {"width", width},
                                 {"height", height},
                                 {"depth_kind", depth_kind},
                                 {"intrinsics", intrinsics}};
             if (depth_scale_m_per_unit) j["depth_scale_m_per_unit"] = *depth_scale_m_per_unit;
             if (distortion) j["distortion"] = *distortion;
             return CameraFileFromJson(j, JsonPlace("Camera()"));
           }),
           py::arg("fx"), py::arg("fy"), py::arg("cx"), py::arg("cy"), py::arg("width"), py::arg("height"),
           py::arg("depth_kind") = "z", py::arg("depth_scale_m_per_unit") = py::none(),
           py::arg("distortion") = py::none(), py::arg("intrinsics") = "calibrated",
           "Checked as a camera file is (grasp.InputError naming the bad value).")
      .def_static("from_dict", &CameraFromDict, py::arg("d"), "A camera from its JSON object (a dict).")
      .def_property_readonly("fx", [](const CameraFile& c) { return c.intrinsics.fx; })
      .def_property_readonly("fy", [](const CameraFile& c) { return c.intrinsics.fy; })
      .def_property_readonly("cx", [](const CameraFile& c) { return c.intrinsics.cx; })
      .def_property_readonly("cy", [](const CameraFile& c) { return c.intrinsics.cy; })
      .def_property_readonly("width", [](const CameraFile& c) { return c.intrinsics.width; })
      .def_property_readonly("height", [](const CameraFile& c) { return c.intrinsics.height; })
      .def_property_readonly(
          "depth_kind", [](const CameraFile& c) { return ToString(c.depth_kind); },
          "'z' (along the optical axis) or 'range' (along the pixel's ray)")
      .def_property_readonly(
          "source", [](const CameraFile& c) { return ToString(c.source); },
          "'calibrated' or 'nominal' (grasps refined through nominal intrinsics are approximate)")
      .def_readonly("depth_scale_m_per_unit", &CameraFile::depth_scale_m_per_unit)
      .def_readonly("distortion", &CameraFile::distortion, "k1, k2, p1, p2, k3 (OpenCV's order), or None")
      .def_property_readonly(
          "K", [](const CameraFile& c) { return ToArray(c.K()); }, "3x3 camera matrix")
      .def(
          "to_dict", [](const CameraFile& c) { return ToPython(ToJson(c)); }, "The camera file's JSON object.")
      .def("__repr__", &CameraRepr);
  m.def(
      "load_camera", [](py::object path) { return LoadCameraFile(PathArg(path)); }, py::arg("path"),
      "Reads a camera file (or an intrinsics file {fx, fy, cx, cy, width, height}); grasp.InputError names the "
      "file and the key.");

  py::class_<GripperModel>(m, "Gripper", "A parallel gripper's geometry (metres): the Dobot Magician's kit by default.")
      .def(py::init([](py::object d) {
             if (d.is_none()) return GripperModel{};
             return GripperFromJson(FromPython(d, "gripper"), JsonPlace("gripper"));
           }),
           py::arg("d") = py::none(), "From a gripper file's JSON object (a dict); None: the default kit.")
      .def_readonly("max_opening_m", &GripperModel::max_opening_m)
      .def_readonly("finger_width_m", &GripperModel::finger_width_m)
      .def_readonly("plate_size_m", &GripperModel::plate_size_m)
      .def_readonly("finger_length_m", &GripperModel::finger_length_m)
      .def_readonly("clearance_m", &GripperModel::clearance_m)
      .def_readonly("finger_depth_m", &GripperModel::finger_depth_m)
      .def("to_dict", [](const GripperModel& g) { return ToPython(ToJson(g)); })
      .def("__eq__", [](const GripperModel& a, const GripperModel& b) { return a == b; })
      .def("__repr__", [](const GripperModel& g) {
        return "Gripper(max_opening_m=" + ShortNumber(g.max_opening_m) +
               ", plate_size_m=" + ShortNumber(g.plate_size_m) + ")";
      });
  m.def(
      "load_gripper", [](py::object path) { return LoadGripper(PathArg(path)); }, py::arg("path"),
      "Reads a gripper file (JSON).");

  m.def(
      "read_color",
      [](py::object path) {
        const std::string p = PathArg(path);
        return ToArray(WithoutGil([&] { return ReadColor(p); }));
      },
      py::arg("path"), "A colour image as an HxWx3 uint8 array, BGR (OpenCV's order).");
  m.def(
      "read_depth",
      [](py::object path, const CameraFile* camera) {
        const std::string p = PathArg(path);
        return ToArray(WithoutGil([&] { return camera ? ReadDepthFrame(p, camera).depth_m : ReadDepth(p); }));
      },
      py::arg("path"), py::arg("camera") = py::none(),
      "A depth image as an HxW float32 array of metres (0: no measurement): through the camera file's scale "
      "(and undistorted, its size checked) when given, else by the file type's default (16-bit PNG millimetres, "
      "float TIFF metres).");

  py::class_<pipeline::DetectionFrame>(m, "Frame",
                                       "A colour + depth pair as `grasp detect --rgb --depth [--camera]` reads it.")
      .def_property_readonly("bgr", [](const pipeline::DetectionFrame& f) { return ToArray(f.bgr, false); })
      .def_property_readonly(
          "depth", [](const pipeline::DetectionFrame& f) { return ToArray(f.depth_m, false); },
          "float32 metres (read-only: a view of the frame)")
      .def_readonly("camera", &pipeline::DetectionFrame::camera, "The camera file read with it, or None")
      .def_readonly("depth_note", &pipeline::DetectionFrame::depth_note, "How the depth was read")
      .def("__repr__", [](const pipeline::DetectionFrame& f) {
        return "Frame(" + std::to_string(f.bgr.cols) + "x" + std::to_string(f.bgr.rows) +
               (f.camera ? ", " + CameraRepr(*f.camera) : std::string(", no camera")) + ")";
      });
  m.def(
      "load_frame",
      [](py::object rgb, py::object depth, py::object camera) {
        const std::string r = PathArg(rgb), d = PathArg(depth), c = PathArg(camera);
        return WithoutGil([&] { return pipeline::ReadDetectionFrame(r, d, c, ""); });
      },
      py::arg("rgb"), py::arg("depth"), py::arg("camera") = py::none(),
      "Reads a colour + depth pair: through the camera file when given (the depth in its units, both undistorted, "
      "sizes checked), else by the files' defaults.");
}

}  // namespace grasp::python
