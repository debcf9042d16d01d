#include <grasp/calibrate/calibrate_recording.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include <grasp/core/io_util.h>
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
  c.distortion = r.camera.distortion;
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

HandEyeEstimate EstimateFromCalibration(const HandEyeCalibration& c, HandEyeSetup setup) {
  HandEyeEstimate e;
  e.camera_pose = setup == HandEyeSetup::kEyeToHand ? c.base_from_camera : c.flange_from_camera;
  e.marker_pose = setup == HandEyeSetup::kEyeToHand ? c.flange_from_marker : c.base_from_marker;
  return e;
}

std::string SolveFailureDetails(const HandEyeReport& rep) {
  std::string words;
  for (const auto& w : rep.observability.unobservable) words += "\n  unobservable: " + w;
  if (!rep.observability.eigenvalues.empty()) {
    std::ostringstream ev;
    ev.precision(3);
    for (double e : rep.observability.eigenvalues) ev << " " << e;
    words += "\n  eigenvalues of the information matrix (scaled):" + ev.str();
  }
  return words;
}

CalibrateResult CalibrateRecording(Recording r, const CalibrateOptions& options, const std::string& where) {
  if (options.marker_z_in_flange_m) r.facts.marker_z_in_flange_m = *options.marker_z_in_flange_m;
  if (options.camera_z_in_flange_m) r.facts.camera_z_in_flange_m = *options.camera_z_in_flange_m;
  CalibrateResult out;
  const HandEyeProblem p = ProblemFromRecording(r, &out.dropped);
  HandEyeOptions ho;
  ho.corner_sigma_px = options.corner_sigma_px;
  ho.leave_one_out = options.leave_one_out;
  out.report = SolveHandEye(p, ho);
  if (!out.report.success) throw InputError(where + ": " + out.report.message + SolveFailureDetails(out.report));
  out.calibration = CalibrationFromReport(r, out.report);
  return out;
}

Verification VerifyCalibration(const Recording& r, const HandEyeCalibration& c, const std::string& calibration_name) {
  if (c.setup != r.setup)
    throw InputError(calibration_name + ": setup " + ToString(c.setup) + " but the recording is " + ToString(r.setup));
  HandEyeProblem p = ProblemFromRecording(r);
  p.camera.intrinsics = c.intrinsics;
  p.camera.distortion = c.distortion;
  const HandEyeEstimate e = EstimateFromCalibration(c, r.setup);
  Verification out;
  double sp = 0, sm = 0, worst = 0;
  int n = 0;
  for (int i = 0; i < p.NumViews(); ++i) {
    const ViewResiduals vr = ViewErrors(p, i, e);
    double vp = 0, vm = 0, vmax = 0;
    for (size_t k = 0; k < vr.px.size(); ++k) {
      vp += vr.px[k] * vr.px[k];
      vm += vr.mm[k] * vr.mm[k];
      vmax = std::max(vmax, vr.px[k]);
    }
    sp += vp, sm += vm, n += static_cast<int>(vr.px.size());
    worst = std::max(worst, vmax);
    ViewVerification v;
    v.view = p.view_names[i];
    v.corners = static_cast<int>(vr.px.size());
    v.rms_px = std::sqrt(vp / vr.px.size());
    v.max_px = vmax;
    v.rms_mm = std::sqrt(vm / vr.px.size());
    out.views.push_back(v);
  }
  out.rms_px = n ? std::sqrt(sp / n) : NAN;
  out.rms_mm = n ? std::sqrt(sm / n) : NAN;
  out.max_px = worst;
  return out;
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
