// The verification report grasp-verification/1 (calibrate_recording_io.h), and the calibration a solve gives with
// its JSON solver report (CalibrationFromReport, calibrate_recording.h).
#include <grasp/calibrate/calibrate_recording_io.h>

#include <cmath>

#include <nlohmann/json.hpp>

#include <grasp/core/json_io.h>

namespace grasp::calibrate {

namespace {

constexpr const char* kVerificationFormat = "grasp-verification/1";

double NumberOrNan(const JsonIn& j, const char* key) {
  const auto v = j.Find(key);
  return !v || v->IsNull() ? NAN : v->Number(NumberRange::NonNegative());
}

}  // namespace

HandEyeCalibration CalibrationFromReport(const Recording& r, const HandEyeReport& rep) {
  HandEyeCalibration c;
  c.setup = r.setup;
  if (r.setup == HandEyeSetup::kEyeToHand) {
    c.base_from_camera = rep.estimate.camera_pose;
    c.flange_from_marker = rep.estimate.marker_pose;
  } else {
    c.flange_from_camera = rep.estimate.camera_pose;
    c.base_from_marker = rep.estimate.marker_pose;
  }
  c.intrinsics = r.camera.intrinsics;
  c.distortion = r.camera.DistortionOrZero();
  if (r.facts.table_plane) c.table_plane_in_base = Plane{Eigen::Vector3d::UnitZ(), -r.facts.table_plane->z_in_base_m};
  c.stddev = rep.stddev;
  c.rms_px = rep.rms_px;
  c.rms_mm = rep.rms_mm;
  c.loo = rep.loo;
  c.observability = rep.observability;
  c.arm = r.arm;
  c.solver = {{"closed_form", ToString(rep.closed_form)},
              {"initial_cost", rep.initial_cost},
              {"final_cost", rep.final_cost},
              {"iterations", rep.iterations},
              {"views", rep.views_used},
              {"corners", rep.corners_used}};
  return c;
}

nlohmann::json ToJson(const Verification& v) {
  nlohmann::json views = nlohmann::json::array();
  for (const auto& w : v.views)
    views.push_back(
        {{"view", w.view}, {"corners", w.corners}, {"rms_px", w.rms_px}, {"max_px", w.max_px}, {"rms_mm", w.rms_mm}});
  return {{"format", kVerificationFormat},
          {"views", views},
          {"rms_px", v.rms_px},
          {"rms_mm", v.rms_mm},
          {"max_px", v.max_px}};
}

Verification VerificationFromJson(const nlohmann::json& j, const JsonPlace& where) {
  CheckFormatTag(j, kVerificationFormat, where, Untagged::kAccepted);
  const JsonIn in(j, where);
  Verification v;
  // A report: null (written for NaN, nothing to measure) reads as NaN.
  v.rms_px = NumberOrNan(in, "rms_px");
  v.rms_mm = NumberOrNan(in, "rms_mm");
  v.max_px = NumberOrNan(in, "max_px");
  for (const JsonIn& w : in["views"].Items()) {
    ViewVerification x;
    w.Get("view", &x.view);
    w.Get("corners", &x.corners, NumberRange::NonNegative());
    x.rms_px = NumberOrNan(w, "rms_px");
    x.max_px = NumberOrNan(w, "max_px");
    x.rms_mm = NumberOrNan(w, "rms_mm");
    v.views.push_back(x);
  }
  return v;
}

}  // namespace grasp::calibrate
