#include <grasp/calibrate/hand_eye.h>

#include <algorithm>
#include <cmath>

#include <grasp/core/io_util.h>

namespace grasp::calibrate {

ceres::Solver::Options DefaultHandEyeSolverOptions() {
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = 200;
  so.num_threads = 1;
  so.function_tolerance = 1e-12;
  so.parameter_tolerance = 1e-12;
  so.gradient_tolerance = 1e-14;
  return so;
}

ceres::Covariance::Options DefaultHandEyeCovarianceOptions() {
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.num_threads = 1;
  return co;
}

void HandEyeOptions::Check() const {
  if (!(corner_sigma_px > 0)) throw InputError("hand-eye: corner_sigma_px must be positive");
  if (!(huber_sigmas > 0)) throw InputError("hand-eye: huber_sigmas must be positive");
  if (model_arm_noise && !(arm_sigma_mm > 0 && arm_sigma_deg > 0))
    throw InputError("hand-eye: arm_sigma_mm and arm_sigma_deg must be positive when the arm's noise is modelled");
  if (solver_options.max_num_iterations < 1)
    throw InputError("hand-eye: solver_options.max_num_iterations must be at least 1");
  std::string why;
  if (!solver_options.IsValid(&why)) throw InputError("hand-eye: solver_options: " + why);
  observability.Check();
}

std::string ToString(ClosedForm f) {
  switch (f) {
    case ClosedForm::kNone:
      return "";
    case ClosedForm::kDof4Linear:
      return "dof4_linear";
    case ClosedForm::kDof4Kabsch:
      return "dof4_kabsch";
    case ClosedForm::kDof6Kronecker:
      return "dof6_kronecker";
  }
  return "";
}

std::string CameraPoseName(HandEyeSetup s) {
  return s == HandEyeSetup::kEyeToHand ? "base_from_camera" : "flange_from_camera";
}
std::string MarkerPoseName(HandEyeSetup s) {
  return s == HandEyeSetup::kEyeToHand ? "flange_from_marker" : "base_from_marker";
}

std::vector<ParameterName> TangentNames(HandEyeSetup setup) {
  const bool e2h = setup == HandEyeSetup::kEyeToHand;
  const std::string a = e2h ? "the base" : "the flange", f = e2h ? "the flange" : "the base";
  const std::string a_in = e2h ? "in the base" : "on the flange", f_in = e2h ? "on the flange" : "in the base";
  std::vector<ParameterName> n;
  for (const char* ax : {"x", "y", "z"}) n.push_back({std::string("camera rotation about ") + a + "'s " + ax, false});
  for (const char* ax : {"x", "y", "z"}) n.push_back({std::string("camera ") + ax + " " + a_in, true});
  for (const char* ax : {"x", "y", "z"}) n.push_back({std::string("marker rotation about ") + f + "'s " + ax, false});
  for (const char* ax : {"x", "y", "z"}) n.push_back({std::string("marker ") + ax + " " + f_in, true});
  return n;
}

HandEyeProblem ProblemFromRecording(const Recording& r, std::vector<std::string>* dropped) {
  HandEyeProblem p;
  p.setup = r.setup;
  p.marker = r.marker;
  p.camera = r.camera;
  p.facts = r.facts;
  for (const auto& v : r.views) {
    if (!v.corners || v.corners->size() < 4) {
      if (dropped) dropped->push_back(v.name);
      continue;
    }
    p.view_names.push_back(v.name);
    p.arm_poses.push_back(r.setup == HandEyeSetup::kEyeToHand ? v.base_from_flange : v.base_from_flange.inverse());
    p.corners.push_back(*v.corners);
  }
  return p;
}

std::vector<std::optional<Eigen::Isometry3d>> CameraFromMarkerPnP(const HandEyeProblem& p) {
  std::vector<std::optional<Eigen::Isometry3d>> out;
  for (const auto& c : p.corners) out.push_back(EstimateCameraFromMarker(c, p.marker, p.camera));
  return out;
}

bool IsFourAxisMotion(const HandEyeProblem& p, double tol_rad) {
  for (const auto& b : p.arm_poses)
    if (std::acos(std::clamp(b.linear()(2, 2), -1.0, 1.0)) > tol_rad) return false;
  return true;
}

bool FixesMarkerZ(const HandEyeProblem& p) {
  return p.setup == HandEyeSetup::kEyeToHand && p.facts.marker_z_in_flange_m.has_value();
}
bool FixesCameraZ(const HandEyeProblem& p) {
  return p.setup == HandEyeSetup::kEyeInHand && p.facts.camera_z_in_flange_m.has_value();
}

HandEyeEstimate ApplyHeightFact(const HandEyeProblem& p, HandEyeEstimate e) {
  // The 4-axis null direction: for eye_to_hand, raising the marker on the flange by d and the camera in the base
  // by d leaves every image unchanged; for eye_in_hand, the camera on the flange and the marker in the base.
  if (FixesMarkerZ(p)) {
    const double d = *p.facts.marker_z_in_flange_m - e.marker_pose.translation().z();
    e.marker_pose.translation().z() += d;
    e.camera_pose.translation().z() += d;
  } else if (FixesCameraZ(p)) {
    const double d = *p.facts.camera_z_in_flange_m - e.camera_pose.translation().z();
    e.camera_pose.translation().z() += d;
    e.marker_pose.translation().z() += d;
  }
  return e;
}

ViewResiduals ViewErrors(const HandEyeProblem& p, int view, const HandEyeEstimate& e) {
  ViewResiduals out;
  const Eigen::Isometry3d camera_from_marker = e.camera_pose.inverse() * p.arm_poses[view] * e.marker_pose;
  const Eigen::Vector3d n = camera_from_marker.linear().col(2);
  const Eigen::Vector3d o = camera_from_marker.translation();
  const auto& obs = p.corners[view];
  for (size_t k = 0; k < obs.size(); ++k) {
    const Eigen::Vector3d pc = camera_from_marker * p.marker.CornerInMarker(obs.ids[k]);
    out.px.push_back((p.camera.Project(pc) - obs.pixels[k]).norm());
    // The observed pixel's ray met with the predicted marker plane.
    const Eigen::Vector2d u = UndistortPixel(p.camera, obs.pixels[k]);
    const Eigen::Vector3d ray(u.x(), u.y(), 1.0);
    const double denom = n.dot(ray);
    out.mm.push_back(std::abs(denom) > 1e-9 ? (ray * (n.dot(o) / denom) - pc).norm() * 1e3 : NAN);
  }
  return out;
}

HandEyeReport SolveHandEye(const HandEyeProblem& p, const HandEyeOptions& options) {
  options.Check();
  HandEyeReport rep;
  if (p.NumViews() < 3) {
    rep.message = "at least 3 views with marker corners are needed, got " + std::to_string(p.NumViews());
    return rep;
  }
  const auto cm = CameraFromMarkerPnP(p);
  std::optional<HandEyeEstimate> start;
  ClosedForm closed_form = ClosedForm::kNone;
  if (IsFourAxisMotion(p)) start = ClosedFormDof4(p, cm, &closed_form);
  if (!start) {
    // Also when the 4-axis form gave nothing: the report names the form that gave the start.
    start = ClosedFormDof6(p, cm);
    closed_form = ClosedForm::kDof6Kronecker;
  }
  if (!start) {
    rep.closed_form = closed_form;
    rep.message = "no closed-form start: too few views with a marker pose";
    return rep;
  }
  rep = RefineHandEye(p, *start, options);
  rep.closed_form = closed_form;
  if (!rep.success || !options.leave_one_out) return rep;
  HandEyeOptions lo = options;
  lo.compute_covariance = false;
  lo.leave_one_out = false;
  const HandEyeEstimate full = rep.estimate;
  rep.loo = LeaveOneOutResiduals(p, [&](const HandEyeProblem& q) -> std::optional<HandEyeEstimate> {
    const HandEyeReport r = RefineHandEye(q, full, lo);
    if (!r.success) return std::nullopt;
    return r.estimate;
  });
  return rep;
}

}  // namespace grasp::calibrate
