// The hand-eye bundle adjustment, as steps that can be read (and called) one at a time:
//   set-up     BundleAdjustmentParameters + BuildHandEyeProblem: the corners' reprojection under a robust loss,
//              the arm's repeatability as per-view priors, the facts (table plane, touched points, heights)
//   solve      SolveBundleAdjustment (options.solver_options) and ReprojectionRms
//   analysis   MarginalInformation (J^T J with the arm's corrections marginalised out), FreeParameterNames,
//              UnobservableMessage
//   covariance CovarianceStddev (options.covariance_options), scaled by the a-posteriori variance factor
// RefineHandEye runs them in that order.
#pragma once

#include <array>
#include <map>
#include <string>
#include <vector>

#include <ceres/ceres.h>
#include <Eigen/Core>

#include <grasp/calibrate/hand_eye_problem.h>

namespace grasp::calibrate {

// Throws InputError when a fact does not belong to the problem's setup (a table plane for eye_in_hand, ...).
void CheckFactsFitSetup(const HandEyeProblem& p);

// The parameter blocks Ceres works on: C and M as (quaternion x y z w, translation) and each view's correction of
// the arm's reported pose (rotation vector, translation; zero to start).
struct BundleAdjustmentParameters {
  double qc[4], tc[3], qm[4], tm[3];
  std::vector<std::array<double, 6>> arm;
  BundleAdjustmentParameters(const HandEyeEstimate& start, int num_views);
  HandEyeEstimate Estimate() const;  // quaternions normalised
};

// What BuildHandEyeProblem put into a problem.
struct BundleAdjustmentContents {
  int views = 0, corners = 0;       // views with corners, corners over them
  std::vector<std::string> fixed;   // the facts used, in words
  std::vector<double*> arm_blocks;  // the per-view corrections that are free (model_arm_noise)
};

// Adds every residual of `p` to `problem` over the blocks of `x`: with the Huber loss (`robust`, for the solve) or
// without (for the information matrix: a robust loss at a poor fit would hide information that the data holds).
// Adds nothing beyond the arm's blocks when no view has corners (views == 0).
BundleAdjustmentContents BuildHandEyeProblem(const HandEyeProblem& p, const HandEyeOptions& options, bool robust,
                                             BundleAdjustmentParameters* x, ceres::Problem* problem);

// ceres::Solve with options.solver_options.
ceres::Solver::Summary SolveBundleAdjustment(const HandEyeOptions& options, ceres::Problem* problem);

// Root mean square over every corner of the per-corner errors in pixels and in the marker's plane (millimetres,
// non-finite ones counted as 0).
struct ReprojectionRms {
  double px = 0, mm = 0;
};
ReprojectionRms ComputeReprojectionRms(const HandEyeProblem& p, const HandEyeEstimate& e);

// The tangent coordinates left free by the height facts, in the order of the information matrix.
std::vector<ParameterName> FreeParameterNames(const HandEyeProblem& p);

// The information matrix of the free C and M coordinates at `x`: J^T J of `plain` (a problem built without the
// robust loss over the same blocks), the arm's corrections `arm_blocks` marginalised out by a Schur complement.
Eigen::MatrixXd MarginalInformation(const HandEyeProblem& p, BundleAdjustmentParameters* x,
                                    const std::vector<double*>& arm_blocks, ceres::Problem* plain);

// The failure message for an unobservable solve: the directions in words and what to record or give next.
std::string UnobservableMessage(const HandEyeProblem& p, const Observability& observability);

// Standard deviations of C and M's tangent coordinates ("base_from_camera.rx_deg", "flange_from_marker.ty_m", ...)
// from ceres::Covariance over `problem` (the solved one), scaled by the a-posteriori variance factor
// 2 final_cost / (2 corners - free parameters). Empty when the covariance cannot be computed.
std::map<std::string, double> CovarianceStddev(const HandEyeProblem& p, const HandEyeOptions& options,
                                               const BundleAdjustmentParameters& x, int corners, int free_parameters,
                                               double final_cost, ceres::Problem* problem);

// Bundle adjustment only, from a given start (used by SolveHandEye, leave-one-out and the benchmark): set-up,
// solve, observability and (options.compute_covariance) covariance. The report's closed_form is kNone.
HandEyeReport RefineHandEye(const HandEyeProblem& p, const HandEyeEstimate& start, const HandEyeOptions& options);

}  // namespace grasp::calibrate
