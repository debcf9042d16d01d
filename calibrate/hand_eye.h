// Hand-eye calibration from marker corners: closed-form starts and a pixel-level bundle adjustment (Ceres).
// This header gathers the pieces, one file per concern:
//   hand_eye_problem.h    the problem, estimate, options and report types, residuals of a view, height facts
//   closed_form_dof4.h    the 4-axis linear start;   closed_form_kabsch.h its fallback for poor motions
//   closed_form_dof6.h    the 6-DOF Kronecker start
//   hand_eye_costs.h      the Ceres cost functions
//   bundle_adjustment.h   set-up, solve, observability and covariance steps (RefineHandEye)
//   leave_one_out.h       leave-one-out residuals with any solver
//   opencv_hand_eye.h     OpenCV's methods as references
//   rotations.h           nearest rotation, robust rotation mean, errors between transforms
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

#include <grasp/calibrate/bundle_adjustment.h>
#include <grasp/calibrate/closed_form_dof4.h>
#include <grasp/calibrate/closed_form_dof6.h>
#include <grasp/calibrate/closed_form_kabsch.h>
#include <grasp/calibrate/hand_eye_problem.h>
#include <grasp/calibrate/leave_one_out.h>
#include <grasp/calibrate/opencv_hand_eye.h>
#include <grasp/calibrate/rotations.h>

namespace grasp::calibrate {

// The whole solve: closed-form start (ClosedFormDof4 for 4-axis motion, else or when it gives nothing
// ClosedFormDof6; the report's closed_form names the one that ran), bundle adjustment, observability, covariance,
// optional leave-one-out.
HandEyeReport SolveHandEye(const HandEyeProblem& p, const HandEyeOptions& options = {});

}  // namespace grasp::calibrate
