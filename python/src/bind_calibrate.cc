// grasp.Calibration (a hand-eye calibration file, with each parameter's standard deviation), grasp.calibrate
// (`grasp calibrate --recording`), grasp.plan (`grasp plan`) and grasp.Targets.
#include <cmath>

#include <pybind11/stl.h>

#include "python/src/bindings.h"
#include "python/src/convert.h"
#include <grasp/calibrate/calibrate_recording_io.h>
#include <grasp/calibrate/calibrate_request.h>
#include <grasp/calibrate/calibration_plan_io.h>
#include <grasp/calibrate/calibration_io.h>
#include <grasp/calibrate/hand_eye_problem.h>
#include <grasp/core/gripper_io.h>
#include <grasp/detect/predictions_io.h>
#include <grasp/pipeline/plan.h>
#include <grasp/pipeline/targets_io.h>

namespace grasp::python {

namespace {

py::array Matrix(const Eigen::Isometry3d& t) {
  py::array_t<double> a({4, 4});
  auto r = a.mutable_unchecked<2>();
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) r(i, j) = t.matrix()(i, j);
  return a;
}

// A calibration read from a file keeps its path: grasp.plan records it in the targets as the command does.
struct PyCalibration {
  calibrate::HandEyeCalibration c;
  std::string path;
};

struct PyCalibrateResult {
  PyCalibration calibration;
  std::vector<std::string> dropped, notes;
  std::string summary;
};

}  // namespace

void BindCalibrate(py::module_& m) {
  py::class_<PyCalibration>(m, "Calibration",
                            "A hand-eye calibration (grasp-calibration/1): the camera's pose, the marker's, the "
                            "intrinsics, the fit's residuals and each parameter's standard deviation.")
      .def_property_readonly(
          "setup", [](const PyCalibration& p) { return calibrate::ToString(p.c.setup); },
          "'eye_to_hand' (camera fixed, marker on the flange) or 'eye_in_hand'")
      .def_property_readonly(
          "base_from_camera", [](const PyCalibration& p) { return Matrix(p.c.base_from_camera); },
          "4x4 rigid transform, metres (eye_to_hand)")
      .def_property_readonly("flange_from_marker",
                             [](const PyCalibration& p) { return Matrix(p.c.flange_from_marker); })
      .def_property_readonly(
          "flange_from_camera", [](const PyCalibration& p) { return Matrix(p.c.flange_from_camera); },
          "4x4 rigid transform, metres (eye_in_hand)")
      .def_property_readonly("base_from_marker", [](const PyCalibration& p) { return Matrix(p.c.base_from_marker); })
      .def_property_readonly("camera",
                             [](const PyCalibration& p) { return CameraFile::Of(p.c.intrinsics, p.c.distortion); })
      .def_property_readonly(
          "stddev", [](const PyCalibration& p) { return p.c.stddev; },
          "Each parameter's standard deviation from the fit's information matrix (m or deg, "
          "named in the key)")
      .def_property_readonly("rms_px", [](const PyCalibration& p) { return p.c.rms_px; })
      .def_property_readonly("rms_mm", [](const PyCalibration& p) { return p.c.rms_mm; })
      .def_property_readonly("observability",
                             [](const PyCalibration& p) { return ToPython(calibrate::ToJson(p.c)["observability"]); })
      .def_readonly("path", &PyCalibration::path, "The file it was read from ('' when solved here)")
      .def("to_dict", [](const PyCalibration& p) { return ToPython(calibrate::ToJson(p.c)); })
      .def(
          "save", [](const PyCalibration& p, py::object path) { calibrate::SaveCalibration(p.c, PathArg(path)); },
          py::arg("path"), "Writes the calibration file atomically.")
      .def("__repr__", [](const PyCalibration& p) {
        return "Calibration(" + calibrate::ToString(p.c.setup) + ", rms " + std::to_string(p.c.rms_px) + " px)";
      });
  m.def(
      "load_calibration",
      [](py::object path) {
        const std::string p = PathArg(path);
        return PyCalibration{calibrate::LoadCalibration(p), p};
      },
      py::arg("path"), "Reads a calibration file (grasp-calibration/1).");

  py::class_<PyCalibrateResult>(m, "CalibrateResult")
      .def_readonly("calibration", &PyCalibrateResult::calibration)
      .def_readonly("dropped", &PyCalibrateResult::dropped, "Views with fewer than 4 corners")
      .def_readonly("notes", &PyCalibrateResult::notes, "What was said on the way (views without the marker)")
      .def_readonly("summary", &PyCalibrateResult::summary, "What `grasp calibrate` prints")
      .def("__repr__", [](const PyCalibrateResult& r) { return "CalibrateResult(" + r.summary + ")"; });
  m.def(
      "calibrate",
      [](py::object recording, std::optional<double> marker_z_m, std::optional<double> camera_z_m,
         double corner_sigma_px, bool leave_one_out, py::object out) {
        // The ranges of grasp calibrate's options (apps/cmd_calibrate.cc).
        CheckNumber(corner_sigma_px, NumberRange::Positive(100), "corner_sigma_px");
        if (marker_z_m) CheckNumber(*marker_z_m, NumberRange::Closed(-0.5, 0.5), "marker_z_m");
        if (camera_z_m) CheckNumber(*camera_z_m, NumberRange::Closed(-0.5, 0.5), "camera_z_m");
        calibrate::CalibrateRequest r;
        r.recording = PathArg(recording);
        r.marker_z_m = marker_z_m.value_or(NAN);
        r.camera_z_m = camera_z_m.value_or(NAN);
        r.corner_sigma_px = corner_sigma_px;
        r.no_loo = !leave_one_out;
        r.out = PathArg(out);
        PyCalibrateResult res;
        WithoutGil([&] {
          const calibrate::WarnHook warn = [&res](const std::string& s) { res.notes.push_back(s); };
          // With `out`, what the command runs (the solve, then the file written); without, the solve alone.
          const calibrate::CalibrateResult c =
              r.out.empty() ? calibrate::CalibrateRecordingFile(r, warn) : calibrate::CalibrateFiles(r, warn);
          res.calibration = {c.calibration, r.out};
          res.dropped = c.dropped;
          res.summary = calibrate::FormatCalibrationSummary(c.calibration);
          return 0;
        });
        LogNotes(res.notes);
        return res;
      },
      py::arg("recording"), py::arg("marker_z_m") = py::none(), py::arg("camera_z_m") = py::none(),
      py::arg("corner_sigma_px") = calibrate::CalibrateRequest{}.corner_sigma_px, py::arg("leave_one_out") = true,
      py::arg("out") = py::none(),
      "`grasp calibrate --recording` as a call: the hand-eye transform solved from a recording, with each "
      "parameter's standard deviation; written atomically to `out` when given. A recording that leaves a "
      "direction unobservable raises grasp.NotObservableError naming it.");

  m.def(
      "verify_calibration",
      [](py::object recording, py::object calibration) {
        const std::string r = PathArg(recording), c = PathArg(calibration);
        return ToPython(WithoutGilLogging(
            [&](const Note& note) { return calibrate::ToJson(calibrate::VerifyCalibrationFiles(r, c, note)); }));
      },
      py::arg("recording"), py::arg("calibration"),
      "`grasp calibrate verify` as a call: where the calibration says the marker is, projected onto each view of "
      "the recording, and the error per view (a dict, grasp-verification/1, as --json writes it).");
  m.def(
      "plan_calibration_poses",
      [](py::object recording, py::object calibration, int count) {
        CheckNumber(count, NumberRange::Closed(1, 100), "count");
        calibrate::PlanPosesRequest r;
        r.recording = PathArg(recording);
        r.calibration = PathArg(calibration);
        r.plan.count = count;
        return ToPython(WithoutGilLogging(
            [&](const Note& note) { return calibrate::ToJson(calibrate::PlanPosesForRecording(r, note)); }));
      },
      py::arg("recording"), py::arg("calibration") = py::none(),
      py::arg("count") = calibrate::PlanCalibrationOptions{}.count,
      "`grasp calibrate plan` as a call: the next Dobot poses that add the most information to a recording "
      "(a dict, grasp-calibration-plan/1); from the calibration's estimate, else from a solve of the recording.");

  py::class_<pipeline::Targets>(m, "Targets",
                                "Joint targets (grasp-targets/1): per image, each grasp's plan (pre-grasp, grasp, "
                                "lift) or the reasons it was rejected.")
      .def_property_readonly("planned", [](const pipeline::Targets& t) { return t.summary.planned; })
      .def_property_readonly("grasps", [](const pipeline::Targets& t) { return t.summary.grasps; })
      .def_property_readonly("rejections", [](const pipeline::Targets& t) { return t.summary.rejections; })
      .def_property_readonly("summary", [](const pipeline::Targets& t) { return pipeline::FormatPlanSummary(t, 20); })
      .def("to_dict", [](const pipeline::Targets& t) { return ToPython(pipeline::ToJson(t)); })
      .def(
          "save", [](const pipeline::Targets& t, py::object path) { pipeline::SaveTargets(PathArg(path), t); },
          py::arg("path"))
      .def("__repr__", [](const pipeline::Targets& t) {
        return "Targets(" + std::to_string(t.summary.planned) + " of " + std::to_string(t.summary.grasps) +
               " grasps planned)";
      });

  m.def(
      "plan",
      [](py::object refined, py::object calibration, py::object gripper, double max_approach_tilt_deg,
         double max_closing_tilt_deg, double pre_grasp_mm, double lift_mm, double table_clearance_mm,
         std::optional<double> table_z_mm, std::optional<double> tool_offset_x_mm,
         std::optional<double> tool_offset_y_mm, std::optional<double> tool_offset_z_mm,
         double gripper_closing_angle_deg, bool allow_no_force_closure, py::object out) {
        // The ranges of grasp plan's options (apps/cmd_plan.cc).
        const NumberRange tilt{0, 90, false, true};
        CheckNumber(max_approach_tilt_deg, tilt, "max_approach_tilt_deg");
        CheckNumber(max_closing_tilt_deg, tilt, "max_closing_tilt_deg");
        CheckNumber(pre_grasp_mm, NumberRange::NonNegative(1000), "pre_grasp_mm");
        CheckNumber(lift_mm, NumberRange::NonNegative(1000), "lift_mm");
        CheckNumber(table_clearance_mm, NumberRange::NonNegative(1000), "table_clearance_mm");
        CheckNumber(gripper_closing_angle_deg, NumberRange::Closed(-360, 360), "gripper_closing_angle_deg");
        if (table_z_mm) CheckNumber(*table_z_mm, NumberRange::Any(1e4), "table_z_mm");
        if (tool_offset_x_mm) CheckNumber(*tool_offset_x_mm, NumberRange::Any(1000), "tool_offset_x_mm");
        if (tool_offset_y_mm) CheckNumber(*tool_offset_y_mm, NumberRange::Any(1000), "tool_offset_y_mm");
        if (tool_offset_z_mm) CheckNumber(*tool_offset_z_mm, NumberRange::Any(1000), "tool_offset_z_mm");
        pipeline::PlanRequest r;
        r.max_approach_tilt_deg = max_approach_tilt_deg, r.max_closing_tilt_deg = max_closing_tilt_deg;
        r.pre_mm = pre_grasp_mm, r.lift_mm = lift_mm, r.table_clearance_mm = table_clearance_mm;
        r.table_z_mm = table_z_mm.value_or(NAN);
        r.tool_x = tool_offset_x_mm.value_or(NAN), r.tool_y = tool_offset_y_mm.value_or(NAN);
        r.tool_z = tool_offset_z_mm.value_or(NAN);
        r.closing_angle_deg = gripper_closing_angle_deg;
        r.allow_no_force_closure = allow_no_force_closure;
        std::optional<Predictions> p;
        if (py::isinstance<Predictions>(refined)) {
          p = refined.cast<Predictions>();
          r.in = "refined";
        } else {
          r.in = PathArg(refined);
        }
        std::optional<calibrate::HandEyeCalibration> cal;
        if (py::isinstance<PyCalibration>(calibration)) {
          const auto& pc = calibration.cast<const PyCalibration&>();
          cal = pc.c;
          r.calibration = pc.path;
        } else {
          r.calibration = PathArg(calibration);
        }
        std::optional<GripperModel> given;
        if (py::isinstance<GripperModel>(gripper)) {
          given = gripper.cast<GripperModel>();
          r.gripper = "gripper";
        } else if (!gripper.is_none()) {
          r.gripper = PathArg(gripper);
        }
        const std::string out_path = PathArg(out);
        return WithoutGil([&] {
          if (!cal) cal = calibrate::LoadCalibration(r.calibration);
          if (!p) p = LoadPredictions(r.in);
          if (!given && !r.gripper.empty()) given = LoadGripper(r.gripper);
          pipeline::Targets t = pipeline::PlanLoaded(*p, *cal, r, given);
          if (!out_path.empty()) pipeline::SaveTargets(out_path, t);
          return t;
        });
      },
      py::arg("refined"), py::arg("calibration"), py::arg("gripper") = py::none(),
      py::arg("max_approach_tilt_deg") = pipeline::PlanRequest{}.max_approach_tilt_deg,
      py::arg("max_closing_tilt_deg") = pipeline::PlanRequest{}.max_closing_tilt_deg,
      py::arg("pre_grasp_mm") = pipeline::PlanRequest{}.pre_mm, py::arg("lift_mm") = pipeline::PlanRequest{}.lift_mm,
      py::arg("table_clearance_mm") = pipeline::PlanRequest{}.table_clearance_mm, py::arg("table_z_mm") = py::none(),
      py::arg("tool_offset_x_mm") = py::none(), py::arg("tool_offset_y_mm") = py::none(),
      py::arg("tool_offset_z_mm") = py::none(), py::arg("gripper_closing_angle_deg") = 0.0,
      py::arg("allow_no_force_closure") = false, py::arg("out") = py::none(),
      "`grasp plan` as a call: refined grasps (a file's path or grasp.Predictions with grasp3d) mapped through an "
      "eye-to-hand calibration (a path or grasp.Calibration) into the Dobot Magician's joint targets; the options "
      "by the command's names (None: the calibration's, else the default). Written atomically to `out` when given.");
  m.def(
      "load_targets", [](py::object path) { return pipeline::LoadTargets(PathArg(path)); }, py::arg("path"));
}

}  // namespace grasp::python
