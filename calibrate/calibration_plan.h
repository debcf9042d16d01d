// Planning a calibration: the next K Dobot poses that add the most information to a hand-eye problem.
//
// Each candidate is a joint vector within the arm's limits. Its value is the D-optimality of the information
// matrix (log det of J^T J over the calibration's free parameters) once the view it would give is added: the
// corners it would show, predicted with the current estimate, and their Jacobian (central differences in the
// tangent coordinates of C and M). A pose from which the camera would not see the whole marker, face on, is worth
// nothing. NLopt's DIRECT-L searches the joint box for one pose at a time (greedy: each chosen pose joins the
// problem before the next is searched).
//
// The plan file (`grasp-calibration-plan/1`, written by `grasp calibrate plan --out`):
//   {"format": "grasp-calibration-plan/1", "criterion": "D-optimal (log det of the information)",
//    "log_det_before", "min_eigenvalue_before",
//    "poses": [{"joints_deg": [j1, j2, j3, j4], "dobot": {"x_mm","y_mm","z_mm","r_deg"},
//               "log_det_after", "min_eigenvalue_after"}]}
#pragma once

#include <string>
#include <vector>

#include <grasp/kinematics/dobot_kinematics.h>
#include <grasp/calibrate/hand_eye.h>

namespace grasp::calibrate {

struct PlanCalibrationOptions {
  int count = 5;              // poses to propose
  int max_evaluations = 600;  // NLopt evaluations per pose
  double corner_sigma_px = 0.5;
  int margin_px = 10;  // the marker's corners must be this far inside the image
  void Check() const;
};

struct PlannedPose {
  kinematics::DobotJoints joints;
  kinematics::DobotPose pose;
  double log_det_after = 0;  // D-optimality once this pose is added
  double min_eigenvalue_after = 0;
};

struct CalibrationPlan {
  double log_det_before = 0, min_eigenvalue_before = 0;
  std::vector<PlannedPose> poses;
};

// `p` (eye_to_hand, a Dobot) with its current estimate `e` (from SolveHandEye). Throws InputError for an
// eye_in_hand problem or bad options.
CalibrationPlan PlanCalibration(const HandEyeProblem& p, const HandEyeEstimate& e, const kinematics::DobotGeometry& arm,
                                const PlanCalibrationOptions& options = {});

// The plan file (ToJson, CalibrationPlanFromJson) is in calibration_plan_io.h.

}  // namespace grasp::calibrate
