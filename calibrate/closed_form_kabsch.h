// Closed-form hand-eye start for motions too poor for the linear forms (a line, no turning).
#pragma once

#include <optional>
#include <vector>

#include <grasp/calibrate/hand_eye_problem.h>

namespace grasp::calibrate {

// The camera's rotation by Kabsch between the arm's displacements and the marker's displacements seen by the camera
// (exact when the flange never turns; a line leaves the rotation about it to the completion of the nearest
// rotation), the marker's rotation from the first view, its offset 0 (or the height fact) and the camera's position
// from the mean. `idx`: the views with a marker pose (at least one). nullopt when the answer is not finite.
std::optional<HandEyeEstimate> ClosedFormKabsch(const HandEyeProblem& p,
                                                const std::vector<std::optional<Eigen::Isometry3d>>& camera_from_marker,
                                                const std::vector<int>& idx);

}  // namespace grasp::calibrate
