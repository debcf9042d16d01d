// The hand-eye problem and its answer: what every solver of calibrate/ (closed forms, bundle adjustment, OpenCV's
// references, leave-one-out) takes and gives. The model is described in hand_eye.h.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <ceres/ceres.h>
#include <Eigen/Geometry>

#include <grasp/calibrate/calibration_io.h>
#include <grasp/calibrate/markers.h>
#include <grasp/calibrate/observability.h>
#include <grasp/calibrate/recording.h>

namespace grasp::calibrate {

// The problem, stripped to what the solvers need.
struct HandEyeProblem {
  HandEyeSetup setup = HandEyeSetup::kEyeToHand;
  MarkerSpec marker;
  CameraFile camera;
  CalibrationFacts facts;
  std::vector<std::string> view_names;
  std::vector<Eigen::Isometry3d> arm_poses;  // B_i (hand_eye.h): base_from_flange_i | flange_from_base_i
  std::vector<CornerObservation> corners;    // per view (may be empty: the view is then left out)
  int NumViews() const { return static_cast<int>(arm_poses.size()); }
};

// From a recording whose corners have been detected (DetectCorners) or stored. Views with fewer than 4 corners are
// dropped (their names returned in `dropped`).
HandEyeProblem ProblemFromRecording(const Recording& r, std::vector<std::string>* dropped = nullptr);

struct HandEyeEstimate {
  Eigen::Isometry3d camera_pose = Eigen::Isometry3d::Identity();  // C: base_from_camera | flange_from_camera
  Eigen::Isometry3d marker_pose = Eigen::Isometry3d::Identity();  // M: flange_from_marker | base_from_marker
};

// The Ceres settings of the bundle adjustment (dense QR, one thread, tight tolerances, 200 iterations).
ceres::Solver::Options DefaultHandEyeSolverOptions();
// The covariance settings (dense SVD: the problem is small and may be rank deficient along fixed facts).
ceres::Covariance::Options DefaultHandEyeCovarianceOptions();

struct HandEyeOptions {
  double corner_sigma_px = 0.5;  // the corners' expected noise: residuals are divided by it
  // The arm's reported poses are off by its repeatability: each view gets a correction of the reported
  // base_from_flange (rotation and translation in the base frame; only the yaw for a 4-axis arm) with a Gaussian
  // prior of these standard deviations. Off: the reported poses are taken as exact.
  bool model_arm_noise = true;
  double arm_sigma_mm = 0.2;
  double arm_sigma_deg = 0.05;
  double huber_sigmas = 3.0;  // Huber loss threshold, in units of corner_sigma_px
  bool compute_covariance = true;
  bool leave_one_out = false;
  ObservabilityOptions observability;
  // As COLMAP's BundleAdjustmentOptions::solver_options: the solve's settings, iteration limit included.
  ceres::Solver::Options solver_options = DefaultHandEyeSolverOptions();
  ceres::Covariance::Options covariance_options = DefaultHandEyeCovarianceOptions();
  void Check() const;
};

// The closed form that gave the bundle adjustment its start.
enum class ClosedForm {
  kNone,           // none ran (too few views)
  kDof4Linear,     // ClosedFormDof4's linear solve (closed_form_dof4.h)
  kDof4Kabsch,     // its fallback for motions too poor for the linear solve (closed_form_kabsch.h)
  kDof6Kronecker,  // ClosedFormDof6 (closed_form_dof6.h), also when the 4-axis form gave no start
};
std::string ToString(ClosedForm f);  // "", "dof4_linear", "dof4_kabsch", "dof6_kronecker"

struct HandEyeReport {
  bool success = false;  // false: see `message` (unobservable directions are named there and in observability)
  std::string message;
  ClosedForm closed_form = ClosedForm::kNone;
  HandEyeEstimate start;
  HandEyeEstimate estimate;
  double initial_cost = 0, final_cost = 0;
  int iterations = 0;
  int views_used = 0, corners_used = 0;
  double rms_px = 0, rms_mm = 0;
  Observability observability;
  std::map<std::string, double> stddev;  // "base_from_camera.tz_m", "flange_from_marker.rx_deg", ...
  std::optional<LeaveOneOut> loo;
};

// Per-view marker poses from PnP (nullopt where it fails).
std::vector<std::optional<Eigen::Isometry3d>> CameraFromMarkerPnP(const HandEyeProblem& p);

// True when every B_i turns about the base's vertical only (within `tol_rad`).
bool IsFourAxisMotion(const HandEyeProblem& p, double tol_rad = 1e-3);

// Whether a height fact fixes a translation coordinate: M's z (eye_to_hand's marker_z_in_flange_m) or C's z
// (eye_in_hand's camera_z_in_flange_m).
bool FixesMarkerZ(const HandEyeProblem& p);
bool FixesCameraZ(const HandEyeProblem& p);

// Moves an estimate along the 4-axis null direction (camera z and marker z together) so that the marker's height
// (eye_to_hand: M's z; eye_in_hand: C's z) equals the fact; used to give OpenCV's answers the same fact as ours.
HandEyeEstimate ApplyHeightFact(const HandEyeProblem& p, HandEyeEstimate e);

// Residuals of one view under an estimate: per-corner reprojection error (pixels) and the same error in the
// marker's plane (millimetres: the observed pixel's ray met with the predicted marker plane).
struct ViewResiduals {
  std::vector<double> px;
  std::vector<double> mm;
};
ViewResiduals ViewErrors(const HandEyeProblem& p, int view, const HandEyeEstimate& e);

// Names of the tangent coordinates (rotation about / translation along the frame's axes) for the report.
std::vector<ParameterName> TangentNames(HandEyeSetup setup);
std::string CameraPoseName(HandEyeSetup s);  // "base_from_camera" | "flange_from_camera"
std::string MarkerPoseName(HandEyeSetup s);  // "flange_from_marker" | "base_from_marker"

}  // namespace grasp::calibrate
