// Hand-eye calibration from marker corners: closed-form starts and a pixel-level bundle adjustment (Ceres).
//
// One model covers every setup. With B_i the arm's reported pose for view i,
//   camera_from_marker_i = inverse(C) * B_i * M
//   eye_to_hand: C = base_from_camera,   B_i = base_from_flange_i,   M = flange_from_marker
//   eye_in_hand: C = flange_from_camera, B_i = flange_from_base_i,   M = base_from_marker
// This is AX = ZB (robot-world / hand-eye) with A = camera_from_marker_i, Z = inverse(C), X = inverse(M); the
// classic AX = XB forms are its special cases. A 4-axis arm (every B_i a rotation about the base's vertical only)
// gets its own closed form; the rotation-first 6-DOF closed forms break down on such motions.
//
// The refinement minimises the corners' reprojection error (pixels, with the camera's distortion) under a robust
// loss, plus the facts that fix what the images cannot (marker height, a table plane, touched points). Then the
// information matrix J^T J at the solution says what the data determines; an unobservable direction makes the
// solve fail with the direction named, never an arbitrary number.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include <grasp/calibrate/calibration_io.h>
#include <grasp/calibrate/markers.h>
#include <grasp/calibrate/observability.h>
#include <grasp/calibrate/recording.h>

namespace grasp::calib {

// The problem, stripped to what the solvers need.
struct HandEyeProblem {
  HandEyeSetup setup = HandEyeSetup::kEyeToHand;
  MarkerSpec marker;
  CameraModel camera;
  CalibrationFacts facts;
  std::vector<std::string> view_names;
  std::vector<Eigen::Isometry3d> b;            // B_i as above
  std::vector<CornerObservation> corners;      // per view (may be empty: the view is then left out)
  int NumViews() const { return static_cast<int>(b.size()); }
};

// From a recording whose corners have been detected (DetectCorners) or stored. Views with fewer than 4 corners are
// dropped (their names returned in `dropped`).
HandEyeProblem ProblemFromRecording(const Recording& r, std::vector<std::string>* dropped = nullptr);

struct HandEyeEstimate {
  Eigen::Isometry3d c = Eigen::Isometry3d::Identity();  // base_from_camera | flange_from_camera
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();  // flange_from_marker | base_from_marker
};

struct HandEyeOptions {
  double corner_sigma_px = 0.5;  // the corners' expected noise: residuals are divided by it
  // The arm's reported poses are off by its repeatability: each view gets a correction of the reported
  // base_from_flange (rotation and translation in the base frame; only the yaw for a 4-axis arm) with a Gaussian
  // prior of these standard deviations. Off: the reported poses are taken as exact.
  bool model_arm_noise = true;
  double arm_sigma_mm = 0.2;
  double arm_sigma_deg = 0.05;
  double huber_sigmas = 3.0;     // Huber loss threshold, in units of corner_sigma_px
  int max_iterations = 200;
  bool compute_covariance = true;
  bool leave_one_out = false;
  ObservabilityOptions observability;
  void Check() const;
};

struct HandEyeReport {
  bool success = false;   // false: see `message` (unobservable directions are named there and in observability)
  std::string message;
  std::string closed_form;  // "dof4_linear" | "dof6_kronecker"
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

// Closed-form start for a 4-axis arm: translation equations only (no per-view PnP rotation is trusted for the
// camera's rotation). M's height along the vertical is set from the facts, else 0 (it is not observable).
// Returns nullopt when the motions do not span enough.
std::optional<HandEyeEstimate> ClosedFormDof4(const HandEyeProblem& p,
                                              const std::vector<std::optional<Eigen::Isometry3d>>& camera_from_marker);
// Closed-form start for general motion: rotations by the Kronecker-product linear solve of R_Z R_B = R_A R_X
// (with a second pass over the views that agree), translations by linear least squares.
std::optional<HandEyeEstimate> ClosedFormDof6(const HandEyeProblem& p,
                                              const std::vector<std::optional<Eigen::Isometry3d>>& camera_from_marker);
// True when every B_i turns about the base's vertical only (within `tol_rad`).
bool IsFourAxisMotion(const HandEyeProblem& p, double tol_rad = 1e-3);

// The whole solve: closed-form start, bundle adjustment, observability, covariance, optional leave-one-out.
HandEyeReport SolveHandEye(const HandEyeProblem& p, const HandEyeOptions& options = {});
// Bundle adjustment only, from a given start (used by leave-one-out and by the benchmark).
HandEyeReport RefineHandEye(const HandEyeProblem& p, const HandEyeEstimate& start, const HandEyeOptions& options);

// Residuals of one view under an estimate: per-corner reprojection error (pixels) and the same error in the
// marker's plane (millimetres: the observed pixel's ray met with the predicted marker plane).
struct ViewResiduals {
  std::vector<double> px;
  std::vector<double> mm;
};
ViewResiduals ViewErrors(const HandEyeProblem& p, int view, const HandEyeEstimate& e);

// Leave-one-out with any solver: for each view, `solve` is given the problem without it, and the view's corners are
// predicted from the result. Views whose solve fails are left out (and named in per_view with NaN).
LeaveOneOut LeaveOneOutResiduals(const HandEyeProblem& p,
                                 const std::function<std::optional<HandEyeEstimate>(const HandEyeProblem&)>& solve);

// OpenCV's methods as references (calib3d's calibrateHandEye: TSAI, PARK, HORAUD, ANDREFF, DANIILIDIS;
// calibrateRobotWorldHandEye: SHAH, LI), fed the per-view PnP poses. For calibrateHandEye, M is the average of
// inverse(B_i) C camera_from_marker_i over the views. Returns nullopt when the method gives no finite answer.
std::vector<std::string> OpenCvMethods();
std::optional<HandEyeEstimate> SolveOpenCv(const HandEyeProblem& p, const std::string& method,
                                           const std::vector<std::optional<Eigen::Isometry3d>>& camera_from_marker);

// Moves an estimate along the 4-axis null direction (camera z and marker z together) so that the marker's height
// (eye_to_hand: M's z; eye_in_hand: C's z) equals the fact; used to give OpenCV's answers the same fact as ours.
HandEyeEstimate ApplyHeightFact(const HandEyeProblem& p, HandEyeEstimate e);

// Names of the tangent coordinates (rotation about / translation along the frame's axes) for the report.
std::vector<ParameterName> TangentNames(HandEyeSetup setup);
std::string CName(HandEyeSetup s);  // "base_from_camera" | "flange_from_camera"
std::string MName(HandEyeSetup s);  // "flange_from_marker" | "base_from_marker"

// Rotation (degrees) and translation (millimetres) between two transforms.
double RotationErrorDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);
double TranslationErrorMm(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);

}  // namespace grasp::calib
