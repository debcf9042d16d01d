#include <grasp/calibrate/calibrate_recording.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include <grasp/core/io_util.h>

namespace grasp::calibrate {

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
  if (!out.report.success) {
    const std::string msg = where + ": " + out.report.message + SolveFailureDetails(out.report);
    if (!out.report.observability.unobservable.empty()) throw NotObservableError(msg);
    throw InputError(msg);
  }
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

}  // namespace grasp::calibrate
