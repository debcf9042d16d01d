// Closed-form hand-eye start for general (6-DOF) motion.
#pragma once

#include <optional>
#include <vector>

#include <grasp/calibrate/hand_eye_problem.h>

namespace grasp::calibrate {

// Rotations by the Kronecker-product linear solve of R_Z R_B = R_A R_X (with a second pass over the views that
// agree within 5 degrees), translations by linear least squares. nullopt with fewer than 3 views with a marker pose
// or when the answer is not finite.
std::optional<HandEyeEstimate> ClosedFormDof6(const HandEyeProblem& p,
                                              const std::vector<std::optional<Eigen::Isometry3d>>& camera_from_marker);

}  // namespace grasp::calibrate
